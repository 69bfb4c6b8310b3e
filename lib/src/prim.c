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
static sg_status owners_check(struct sg_txn *tx, uint32_t idx, const char *fn)
{
	const struct sg_ids *o = CPRIM(sg_w_peek(tx, SG_K_PRIM, idx))->owners;
	sg_status st;
	SG_IDS_EACH(o, x, {
		if ((st = sg_w_subcheck(tx, x, fn)))
			return st;
	});
	return SG_OK;
}

static sg_status edit_prim(struct sg_txn *tx, sg_prim p, const char *fn, uint32_t *idx, struct sg_prim_ver **out)
{
	sg_status st;
	if ((st = sg_w_check(tx, SG_K_PRIM, p.id, fn, idx)) || (st = owners_check(tx, *idx, fn)))
		return st;
	if (!(*out = PRIM(sg_w_edit(tx, SG_K_PRIM, *idx))))
		return sg_err(SG_ENOMEM, "%s", fn);
	return SG_OK;
}

static void positions_box(struct sg_prim_ver *e)
{
	const struct sg_blob *b = e->a[SG_ATTR_POSITION];
	uint32_t i;
	sg_box_empty(&e->box);
	if (!b)
		return;
	for (i = 0; i < b->count; i++)
		sg_box_add_point(&e->box, (const float *)b->data + 3 * i);
}

static sg_status do_create(struct sg_txn *tx, sg_prim_type type, sg_prim *out)
{
	uint32_t idx;
	struct sg_ver *v;
	sg_status st = sg_w_create(tx, SG_K_PRIM, &idx, &v);
	if (st)
		return sg_err(st, "sg_prim_create%s", st == SG_EFULL ? ": primitive pool is full" : "");
	PRIM(v)->type = (uint8_t)type;
	out->id = sg_w_handle(tx, SG_K_PRIM, idx);
	return SG_OK;
}

sg_status sg_prim_create(sg_scene *s, sg_prim_type type, sg_prim *out)
{
	if (!out || (unsigned)type >= SG_PRIM_TYPE_COUNT)
		return sg_err(SG_EINVAL, "sg_prim_create: out is NULL or type %d unknown", (int)type);
	SG_WRITER(s, do_create(tx, type, out));
}

static sg_status do_destroy(struct sg_txn *tx, sg_prim p)
{
	const char *fn = "sg_prim_destroy";
	uint32_t idx, i, c, k = 0;
	struct sg_ids *owners, **nb = NULL;
	uint32_t *who = NULL;
	sg_status st = SG_OK;
	if ((st = sg_w_check(tx, SG_K_PRIM, p.id, fn, &idx)))
		return st;
	owners = sg_ids_ref(CPRIM(sg_w_peek(tx, SG_K_PRIM, idx))->owners);
	c = sg_ids_count(owners);
	SG_IDS_EACH(owners, o, {
		if (!st)
			st = sg_w_lockcheck(tx, o, fn);
	});
	if (st)
		goto out;
	if (c && (!(nb = sg_calloc(c, sizeof *nb)) || !(who = sg_calloc(c, sizeof *who)))) {
		st = sg_err(SG_ENOMEM, "%s", fn);
		goto out;
	}
	/* Each owner loses the use by its key: a search, not a scan. */
	{
		struct sg_ids_it it;
		const struct sg_ids *l;
		sg_ids_it_init(&it, owners);
		while (!st && (l = sg_ids_it_next(&it)))
			for (i = 0; i < l->n; i++, k++) {
				struct sg_node_ver *e = NODE(sg_w_edit(tx, SG_K_NODE, sg_ids_leaf(l)[i]));
				who[k] = sg_ids_leaf(l)[i];
				if (!e || sg_ids_remove(e->prims, sg_ids_leaf_keys(l)[i], &nb[k])) {
					st = sg_err(SG_ENOMEM, "%s", fn);
					k++;
					break;
				}
			}
	}
	if (st)
		goto out;
	if ((st = sg_w_kill(tx, SG_K_PRIM, idx))) {
		st = sg_err(st, "%s", fn);
		goto out;
	}
	for (i = 0; i < c; i++) {
		struct sg_node_ver *e = NODE(sg_w_edit(tx, SG_K_NODE, who[i]));
		sg_ids_unref(e->prims);
		e->prims = nb[i];
		nb[i] = NULL;
		sg_w_flag(tx, SG_K_NODE, who[i], SG_CH_BOUNDS);
	}
out:
	for (i = 0; nb && i < c; i++)
		sg_ids_unref(nb[i]);
	sg_free(nb);
	sg_free(who);
	sg_ids_unref(owners);
	return st;
}

sg_status sg_prim_destroy(sg_scene *s, sg_prim p) { SG_WRITER(s, do_destroy(tx, p)); }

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

static sg_status do_set_array(struct sg_txn *tx, sg_prim p, sg_attrib a, struct sg_blob *nb)
{
	uint32_t idx;
	struct sg_prim_ver *e;
	sg_status st = edit_prim(tx, p, "sg_prim_set_array", &idx, &e);
	if (st)
		return st;
	sg_blob_unref(e->a[a]);
	/* The version takes its own reference; the caller keeps and drops its
	 * own (see sg_prim_set_array). */
	e->a[a] = sg_blob_ref(nb);
	if (a == SG_ATTR_POSITION)
		positions_box(e);
	sg_w_flag(tx, SG_K_PRIM, idx, SG_CH_DATA | (a == SG_ATTR_POSITION ? SG_CH_BOUNDS : 0));
	return SG_OK;
}

static sg_status set_array_call(sg_scene *s, sg_prim p, sg_attrib a, struct sg_blob *nb)
{
	SG_WRITER(s, do_set_array(tx, p, a, nb));
}

sg_status sg_prim_set_array(sg_scene *s, sg_prim p, sg_attrib a, const void *data, uint32_t count,
                            sg_data_mode mode, sg_free_fn free_fn, void *free_arg)
{
	struct sg_blob *nb = NULL;
	sg_status st;
	int borrowed = mode == SG_BORROW && data && free_fn;
	if ((unsigned)a >= SG_ATTR_COUNT || (mode != SG_COPY && mode != SG_BORROW) || (count && !data) ||
	    (!count && data) || count > (UINT32_MAX / 16)) {
		st = sg_err(SG_EINVAL, "sg_prim_set_array: bad attribute, mode, data or count");
		goto fail;
	}
	if (count && !finite_data(a, data, count)) {
		st = sg_err(SG_EINVAL, "sg_prim_set_array: %s contain values that are not finite", attr_name[a]);
		goto fail;
	}
	if (count) {
		nb = mode == SG_COPY ? sg_blob_copy(data, count, elem_size[a])
		                     : sg_blob_borrow(data, count, elem_size[a], free_fn, free_arg);
		if (!nb) {
			st = sg_err(SG_ENOMEM, "sg_prim_set_array");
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
	sg_blob_unref(nb);
	return st;
fail:
	if (borrowed)
		free_fn((void *)data, free_arg);
	return st;
}

static sg_status do_edit_array(struct sg_txn *tx, sg_prim p, sg_attrib a, uint32_t first, const void *data,
                               uint32_t count)
{
	const char *fn = "sg_prim_edit_array";
	uint32_t idx;
	const struct sg_blob *cur;
	struct sg_blob *nb;
	struct sg_prim_ver *e;
	sg_status st;
	if ((st = sg_w_check(tx, SG_K_PRIM, p.id, fn, &idx)) || (st = owners_check(tx, idx, fn)))
		return st;
	cur = CPRIM(sg_w_peek(tx, SG_K_PRIM, idx))->a[a];
	if (!cur)
		return sg_err(SG_ENOENT, "%s: primitive has no %s", fn, attr_name[a]);
	if (first > cur->count || count > cur->count - first)
		return sg_err(SG_EINVAL, "%s: range [%u, %u) outside 0..%u", fn, first, first + count, cur->count);
	/* Only now is count known to be what the caller's buffer holds. */
	if (!finite_data(a, data, count))
		return sg_err(SG_EINVAL, "%s: %s contain values that are not finite", fn, attr_name[a]);
	if (!(e = PRIM(sg_w_edit(tx, SG_K_PRIM, idx))) || !(nb = sg_blob_copy(e->a[a]->data, cur->count, cur->elem)))
		return sg_err(SG_ENOMEM, "%s", fn);
	memcpy((char *)nb->data + (size_t)first * nb->elem, data, (size_t)count * nb->elem);
	sg_blob_unref(e->a[a]);
	e->a[a] = nb;
	if (a == SG_ATTR_POSITION)
		positions_box(e);
	sg_w_flag(tx, SG_K_PRIM, idx, SG_CH_DATA | (a == SG_ATTR_POSITION ? SG_CH_BOUNDS : 0));
	return SG_OK;
}

sg_status sg_prim_edit_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, const void *data,
                             uint32_t count)
{
	/* The range is checked (in do_edit_array) before a byte of data is
	 * read: count may be larger than the caller's buffer. */
	if ((unsigned)a >= SG_ATTR_COUNT || !data || !count)
		return sg_err(SG_EINVAL, "sg_prim_edit_array: bad attribute, data or count");
	SG_WRITER(s, do_edit_array(tx, p, a, first, data, count));
}

static sg_status do_set_texture(struct sg_txn *tx, sg_prim p, sg_texture t)
{
	uint32_t idx, ti = 0;
	struct sg_prim_ver *e;
	sg_status st;
	if (t.id && (st = sg_w_check(tx, SG_K_TEX, t.id, "sg_prim_set_texture", &ti)))
		return st;
	if ((st = edit_prim(tx, p, "sg_prim_set_texture", &idx, &e)))
		return st;
	e->tex = t.id ? ti + 1 : 0;
	e->tex_gen = t.id ? sg_handle_gen(t.id) : 0;
	sg_w_flag(tx, SG_K_PRIM, idx, SG_CH_DATA);
	return SG_OK;
}

sg_status sg_prim_set_texture(sg_scene *s, sg_prim p, sg_texture t) { SG_WRITER(s, do_set_texture(tx, p, t)); }

/* ------------------------------------------------------------- getters */
#define PRIM_READER(s, p, fn, ...)                                          \
	do {                                                                \
		struct sg_rd rd;                                            \
		const struct sg_ver *v_;                                    \
		sg_status st_ = sg_r_enter((s), (fn), &rd);                 \
		if (st_)                                                    \
			return st_;                                         \
		if (!(st_ = sg_r_get(&rd, SG_K_PRIM, (p).id, (fn), &v_))) { \
			const struct sg_prim_ver *pv = CPRIM(v_);           \
			__VA_ARGS__;                                        \
		}                                                           \
		sg_r_leave(&rd);                                            \
		return st_;                                                 \
	} while (0)

sg_status sg_prim_get_count(sg_scene *s, sg_prim p, sg_attrib a, uint32_t *count)
{
	if ((unsigned)a >= SG_ATTR_COUNT || !count)
		return sg_err(SG_EINVAL, "sg_prim_get_count: bad attribute or count is NULL");
	PRIM_READER(s, p, "sg_prim_get_count", *count = pv->a[a] ? pv->a[a]->count : 0);
}

sg_status sg_prim_read_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, void *out, uint32_t count)
{
	if ((unsigned)a >= SG_ATTR_COUNT || (!out && count))
		return sg_err(SG_EINVAL, "sg_prim_read_array: bad attribute or out is NULL");
	PRIM_READER(s, p, "sg_prim_read_array", {
		const struct sg_blob *b = pv->a[a];
		uint32_t n = b ? b->count : 0;
		if (!b && (first || count)) /* as sg_prim_edit_array answers */
			st_ = sg_err(SG_ENOENT, "sg_prim_read_array: primitive has no %s", attr_name[a]);
		else if (first > n || count > n - first)
			st_ = sg_err(SG_EINVAL, "sg_prim_read_array: range outside the array");
		else if (count)
			memcpy(out, (const char *)b->data + (size_t)first * b->elem, (size_t)count * b->elem);
	});
}

sg_status sg_prim_get_type(sg_scene *s, sg_prim p, sg_prim_type *type)
{
	if (!type)
		return sg_err(SG_EINVAL, "sg_prim_get_type: type is NULL");
	PRIM_READER(s, p, "sg_prim_get_type", *type = (sg_prim_type)pv->type);
}

sg_status sg_prim_get_key(sg_scene *s, sg_prim p, uint64_t *key)
{
	if (!key)
		return sg_err(SG_EINVAL, "sg_prim_get_key: key is NULL");
	PRIM_READER(s, p, "sg_prim_get_key", *key = pv->key);
}

sg_status sg_prim_get_bounds(sg_scene *s, sg_prim p, float min[3], float max[3])
{
	if (!min || !max)
		return sg_err(SG_EINVAL, "sg_prim_get_bounds: NULL argument");
	PRIM_READER(s, p, "sg_prim_get_bounds", {
		if (pv->box.empty)
			st_ = sg_err(SG_ENOENT, "sg_prim_get_bounds: primitive has no positions");
		else {
			memcpy(min, pv->box.min, 3 * sizeof *min);
			memcpy(max, pv->box.max, 3 * sizeof *max);
		}
	});
}
