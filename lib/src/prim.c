/*
 * prim.c — primitives and their heavy payload (paper 4.1, 4.4).
 *
 * Payload updates are serialized by the manager like every other write, so
 * callers need no lock: a new array is a new blob, swapped into a new
 * version; the old blob lives on while any version or frame uses it.
 */
#include <math.h>
#include <stdlib.h>

#include "write.h"

static const uint32_t elem_size[SG_ATTR_COUNT] = {12, 12, 16, 8, 4};
static const char *const attr_name[SG_ATTR_COUNT] = {"positions", "normals", "colours", "texcoords",
                                                     "indices"};

/* A primitive belongs to every subtree that holds it: another thread's
 * subtree lock over any owner forbids changing it. */
static sg_status owners_check(struct sgi_txn *tx, uint32_t idx, const char *fn)
{
	const struct sgi_ids *o = SGI_CPRIM(sgi_w_peek(tx, SGI_K_PRIM, idx))->owners;
	sg_status st;
	SGI_IDS_EACH(o, x, {
		if ((st = sgi_w_subcheck(tx, x, fn)))
			return st;
	});
	return SG_OK;
}

static sg_status edit_prim(struct sgi_txn *tx, sg_prim p, const char *fn, uint32_t *idx, struct sgi_prim_ver **out)
{
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_PRIM, p.id, fn, idx)) || (st = owners_check(tx, *idx, fn)))
		return st;
	if (!(*out = SGI_PRIM(sgi_w_edit(tx, SGI_K_PRIM, *idx))))
		return sgi_err(SG_ENOMEM, "%s", fn);
	return SG_OK;
}

static void positions_box(struct sgi_prim_ver *e)
{
	const struct sgi_blob *b = e->a[SG_ATTR_POSITION];
	uint32_t i;
	sgi_box_empty(&e->box);
	if (!b)
		return;
	for (i = 0; i < b->count; i++)
		sgi_box_add_point(&e->box, (const float *)b->data + 3 * i);
}

static sg_status do_create(struct sgi_txn *tx, sg_prim_type type, sg_prim *out)
{
	uint32_t idx;
	struct sgi_ver *v;
	sg_status st = sgi_w_create(tx, SGI_K_PRIM, &idx, &v);
	if (st)
		return sgi_err(st, "sg_prim_create%s", st == SG_EFULL ? ": primitive pool is full" : "");
	SGI_PRIM(v)->type = (uint8_t)type;
	out->id = sgi_w_handle(tx, SGI_K_PRIM, idx);
	return SG_OK;
}

sg_status sg_prim_create(sg_scene *s, sg_prim_type type, sg_prim *out)
{
	if (!out || (unsigned)type >= SG_PRIM_TYPE_COUNT)
		return sgi_err(SG_EINVAL, "sg_prim_create: out is NULL or type %d unknown", (int)type);
	SGI_WRITER(s, do_create(tx, type, out));
}

static sg_status do_destroy(struct sgi_txn *tx, sg_prim p)
{
	const char *fn = "sg_prim_destroy";
	uint32_t idx, i, c, k = 0;
	struct sgi_ids *owners, **nb = NULL;
	uint32_t *who = NULL;
	sg_status st = SG_OK;
	if ((st = sgi_w_check(tx, SGI_K_PRIM, p.id, fn, &idx)))
		return st;
	owners = sgi_ids_ref(SGI_CPRIM(sgi_w_peek(tx, SGI_K_PRIM, idx))->owners);
	c = sgi_ids_count(owners);
	SGI_IDS_EACH(owners, o, {
		if (!st)
			st = sgi_w_lockcheck(tx, o, fn);
	});
	if (st)
		goto out;
	if (c && (!(nb = sgi_calloc(c, sizeof *nb)) || !(who = sgi_calloc(c, sizeof *who)))) {
		st = sgi_err(SG_ENOMEM, "%s", fn);
		goto out;
	}
	/* Each owner loses the use by its key: a search, not a scan. */
	{
		struct sgi_ids_it it;
		const struct sgi_ids *l;
		sgi_ids_it_init(&it, owners);
		while (!st && (l = sgi_ids_it_next(&it)))
			for (i = 0; i < l->n; i++, k++) {
				struct sgi_node_ver *e = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, sgi_ids_leaf(l)[i]));
				who[k] = sgi_ids_leaf(l)[i];
				if (!e || sgi_ids_remove(e->prims, sgi_ids_leaf_keys(l)[i], &nb[k])) {
					st = sgi_err(SG_ENOMEM, "%s", fn);
					k++;
					break;
				}
			}
	}
	if (st)
		goto out;
	if ((st = sgi_w_kill(tx, SGI_K_PRIM, idx))) {
		st = sgi_err(st, "%s", fn);
		goto out;
	}
	for (i = 0; i < c; i++) {
		struct sgi_node_ver *e = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, who[i]));
		sgi_ids_unref(e->prims);
		e->prims = nb[i];
		nb[i] = NULL;
		sgi_w_flag(tx, SGI_K_NODE, who[i], SGI_CH_BOUNDS);
	}
out:
	for (i = 0; nb && i < c; i++)
		sgi_ids_unref(nb[i]);
	sgi_free(nb);
	sgi_free(who);
	sgi_ids_unref(owners);
	return st;
}

sg_status sg_prim_destroy(sg_scene *s, sg_prim p) { SGI_WRITER(s, do_destroy(tx, p)); }

static int finite_data(sg_attrib a, const void *data, uint32_t count)
{
	uint32_t i, n = count * (elem_size[a] / 4);
	if (a == SG_ATTR_INDEX)
		return 1;
	for (i = 0; i < n; i++)
		if (!isfinite(((const float *)data)[i]))
			return 0;
	return 1;
}

static sg_status do_set_array(struct sgi_txn *tx, sg_prim p, sg_attrib a, struct sgi_blob *nb)
{
	uint32_t idx;
	struct sgi_prim_ver *e;
	sg_status st = edit_prim(tx, p, "sg_prim_set_array", &idx, &e);
	if (st)
		return st;
	sgi_blob_unref(e->a[a]);
	/* The version takes its own reference; the caller keeps and drops its
	 * own (see sg_prim_set_array). */
	e->a[a] = sgi_blob_ref(nb);
	if (a == SG_ATTR_POSITION)
		positions_box(e);
	sgi_w_flag(tx, SGI_K_PRIM, idx, SGI_CH_DATA | (a == SG_ATTR_POSITION ? SGI_CH_BOUNDS : 0));
	return SG_OK;
}

static sg_status set_array_call(sg_scene *s, sg_prim p, sg_attrib a, struct sgi_blob *nb)
{
	SGI_WRITER(s, do_set_array(tx, p, a, nb));
}

sg_status sg_prim_set_array(sg_scene *s, sg_prim p, sg_attrib a, const void *data, uint32_t count,
                            sg_data_mode mode, sg_free_fn free_fn, void *free_arg)
{
	struct sgi_blob *nb = NULL;
	sg_status st;
	int borrowed = mode == SG_BORROW && data && free_fn;
	if ((unsigned)a >= SG_ATTR_COUNT || (mode != SG_COPY && mode != SG_BORROW) || (count && !data) ||
	    (!count && data) || count > (UINT32_MAX / 16)) {
		st = sgi_err(SG_EINVAL, "sg_prim_set_array: bad attribute, mode, data or count");
		goto fail;
	}
	if (count && !finite_data(a, data, count)) {
		st = sgi_err(SG_EINVAL, "sg_prim_set_array: %s contain values that are not finite", attr_name[a]);
		goto fail;
	}
	if (count) {
		nb = mode == SG_COPY ? sgi_blob_copy(data, count, elem_size[a])
		                     : sgi_blob_borrow(data, count, elem_size[a], free_fn, free_arg);
		if (!nb) {
			st = sgi_err(SG_ENOMEM, "sg_prim_set_array");
			goto fail;
		}
		borrowed = 0; /* the blob owns the free function now */
	}
	st = set_array_call(s, p, a, nb);
	/* Our reference goes whatever happened.  Unref'ing only on failure was
	 * wrong: the body can succeed (the version then owned the blob) and
	 * the implicit commit fail (ENOMEM), whose abort already freed the
	 * version and the blob with it, so the blob was unref'd twice.  With
	 * the version holding its own reference, this drop frees the blob (and
	 * calls a borrowed array's free function) exactly when no version
	 * took it. */
	sgi_blob_unref(nb);
	return st;
fail:
	if (borrowed)
		free_fn((void *)data, free_arg);
	return st;
}

static sg_status do_edit_array(struct sgi_txn *tx, sg_prim p, sg_attrib a, uint32_t first, const void *data,
                               uint32_t count)
{
	const char *fn = "sg_prim_edit_array";
	uint32_t idx;
	const struct sgi_blob *cur;
	struct sgi_blob *nb;
	struct sgi_prim_ver *e;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_PRIM, p.id, fn, &idx)) || (st = owners_check(tx, idx, fn)))
		return st;
	cur = SGI_CPRIM(sgi_w_peek(tx, SGI_K_PRIM, idx))->a[a];
	if (!cur)
		return sgi_err(SG_ENOENT, "%s: primitive has no %s", fn, attr_name[a]);
	if (first > cur->count || count > cur->count - first)
		return sgi_err(SG_EINVAL, "%s: range [%u, %u) outside 0..%u", fn, first, first + count, cur->count);
	/* Only now is count known to be what the caller's buffer holds. */
	if (!finite_data(a, data, count))
		return sgi_err(SG_EINVAL, "%s: %s contain values that are not finite", fn, attr_name[a]);
	if (!(e = SGI_PRIM(sgi_w_edit(tx, SGI_K_PRIM, idx))) || !(nb = sgi_blob_copy(e->a[a]->data, cur->count, cur->elem)))
		return sgi_err(SG_ENOMEM, "%s", fn);
	memcpy((char *)nb->data + (size_t)first * nb->elem, data, (size_t)count * nb->elem);
	sgi_blob_unref(e->a[a]);
	e->a[a] = nb;
	if (a == SG_ATTR_POSITION)
		positions_box(e);
	sgi_w_flag(tx, SGI_K_PRIM, idx, SGI_CH_DATA | (a == SG_ATTR_POSITION ? SGI_CH_BOUNDS : 0));
	return SG_OK;
}

sg_status sg_prim_edit_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, const void *data,
                             uint32_t count)
{
	/* The range is checked (in do_edit_array) before a byte of data is
	 * read: count may be larger than the caller's buffer. */
	if ((unsigned)a >= SG_ATTR_COUNT || !data || !count)
		return sgi_err(SG_EINVAL, "sg_prim_edit_array: bad attribute, data or count");
	SGI_WRITER(s, do_edit_array(tx, p, a, first, data, count));
}

static sg_status do_set_texture(struct sgi_txn *tx, sg_prim p, sg_texture t)
{
	uint32_t idx, ti = 0;
	struct sgi_prim_ver *e;
	sg_status st;
	if (t.id && (st = sgi_w_check(tx, SGI_K_TEX, t.id, "sg_prim_set_texture", &ti)))
		return st;
	if ((st = edit_prim(tx, p, "sg_prim_set_texture", &idx, &e)))
		return st;
	e->tex = t.id ? ti + 1 : 0;
	e->tex_gen = t.id ? sgi_handle_gen(t.id) : 0;
	sgi_w_flag(tx, SGI_K_PRIM, idx, SGI_CH_DATA);
	return SG_OK;
}

sg_status sg_prim_set_texture(sg_scene *s, sg_prim p, sg_texture t) { SGI_WRITER(s, do_set_texture(tx, p, t)); }

/* ------------------------------------------------------------- getters */
#define PRIM_READER(s, p, fn, ...)                                          \
	do {                                                                \
		struct sgi_rd rd;                                            \
		const struct sgi_ver *v_;                                    \
		sg_status st_ = sgi_r_enter((s), (fn), &rd);                 \
		if (st_)                                                    \
			return st_;                                         \
		if (!(st_ = sgi_r_get(&rd, SGI_K_PRIM, (p).id, (fn), &v_))) { \
			const struct sgi_prim_ver *pv = SGI_CPRIM(v_);           \
			__VA_ARGS__;                                        \
		}                                                           \
		sgi_r_leave(&rd);                                            \
		return st_;                                                 \
	} while (0)

sg_status sg_prim_get_count(sg_scene *s, sg_prim p, sg_attrib a, uint32_t *count)
{
	if ((unsigned)a >= SG_ATTR_COUNT || !count)
		return sgi_err(SG_EINVAL, "sg_prim_get_count: bad attribute or count is NULL");
	PRIM_READER(s, p, "sg_prim_get_count", *count = pv->a[a] ? pv->a[a]->count : 0);
}

sg_status sg_prim_read_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, void *out, uint32_t count)
{
	if ((unsigned)a >= SG_ATTR_COUNT || (!out && count))
		return sgi_err(SG_EINVAL, "sg_prim_read_array: bad attribute or out is NULL");
	PRIM_READER(s, p, "sg_prim_read_array", {
		const struct sgi_blob *b = pv->a[a];
		uint32_t n = b ? b->count : 0;
		if (!b && (first || count)) /* as sg_prim_edit_array answers */
			st_ = sgi_err(SG_ENOENT, "sg_prim_read_array: primitive has no %s", attr_name[a]);
		else if (first > n || count > n - first)
			st_ = sgi_err(SG_EINVAL, "sg_prim_read_array: range outside the array");
		else if (count)
			memcpy(out, (const char *)b->data + (size_t)first * b->elem, (size_t)count * b->elem);
	});
}

sg_status sg_prim_get_type(sg_scene *s, sg_prim p, sg_prim_type *type)
{
	if (!type)
		return sgi_err(SG_EINVAL, "sg_prim_get_type: type is NULL");
	PRIM_READER(s, p, "sg_prim_get_type", *type = (sg_prim_type)pv->type);
}

sg_status sg_prim_get_key(sg_scene *s, sg_prim p, uint64_t *key)
{
	if (!key)
		return sgi_err(SG_EINVAL, "sg_prim_get_key: key is NULL");
	PRIM_READER(s, p, "sg_prim_get_key", *key = pv->key);
}

sg_status sg_prim_get_bounds(sg_scene *s, sg_prim p, float min[3], float max[3])
{
	if (!min || !max)
		return sgi_err(SG_EINVAL, "sg_prim_get_bounds: NULL argument");
	PRIM_READER(s, p, "sg_prim_get_bounds", {
		if (pv->box.empty)
			st_ = sgi_err(SG_ENOENT, "sg_prim_get_bounds: primitive has no positions");
		else {
			memcpy(min, pv->box.min, 3 * sizeof *min);
			memcpy(max, pv->box.max, 3 * sizeof *max);
		}
	});
}
