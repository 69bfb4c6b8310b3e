/*
 * node.c — node calls of the component manager: creation, destruction,
 * topology (paper 4.4), attributes, node locks.
 */
#include <math.h>
#include <stdlib.h>

#include "write.h"

static sg_status edit_node(struct sgi_txn *tx, sg_node n, const char *fn, uint32_t *idx,
                           struct sgi_node_ver **out)
{
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, n.id, fn, idx)) || (st = sgi_w_lockcheck(tx, *idx, fn)))
		return st;
	if (!(*out = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, *idx))))
		return sgi_err(SG_ENOMEM, "%s", fn);
	return SG_OK;
}

static sg_status get_node(struct sgi_rd *rd, sg_node n, const char *fn, const struct sgi_node_ver **out)
{
	const struct sgi_ver *v;
	sg_status st = sgi_r_get(rd, SGI_K_NODE, n.id, fn, &v);
	if (!st)
		*out = SGI_CNODE(v);
	return st;
}

/* Runs a getter body between sgi_r_enter and sgi_r_leave. */
#define SGI_READER(s, n, fn, ...)                                            \
	do {                                                                \
		struct sgi_rd rd;                                            \
		const struct sgi_node_ver *nv;                               \
		sg_status st_ = sgi_r_enter((s), (fn), &rd);                 \
		if (st_)                                                    \
			return st_;                                         \
		if (!(st_ = get_node(&rd, (n), (fn), &nv))) {               \
			__VA_ARGS__;                                        \
		}                                                           \
		sgi_r_leave(&rd);                                            \
		return st_;                                                 \
	} while (0)

/* ------------------------------------------------------------ creation */
static sg_status do_create(struct sgi_txn *tx, sg_node *out)
{
	uint32_t idx;
	struct sgi_ver *v;
	sg_status st = sgi_w_create(tx, SGI_K_NODE, &idx, &v);
	if (st == SG_EFULL)
		return sgi_err(st, "sg_node_create: node pool is full");
	if (st)
		return sgi_err(st, "sg_node_create");
	out->id = sgi_w_handle(tx, SGI_K_NODE, idx);
	return SG_OK;
}

sg_status sg_node_create(sg_scene *s, sg_node *out)
{
	if (!out)
		return sgi_err(SG_EINVAL, "sg_node_create: out is NULL");
	SGI_WRITER(s, do_create(tx, out));
}

/* ------------------------------------------------------------ topology */
/* Is `target` an ancestor of `from` (or `from` itself)?  Walks parents
 * upward with a stamp, so shared ancestors are visited once. */
static int reaches_up(struct sgi_txn *tx, uint32_t from, uint32_t target, int *nomem)
{
	uint32_t *stack, n = 0, cap = 64;
	uint32_t stamp = sgi_w_stamp(tx->s);
	int found = 0;
	*nomem = 0;
	if (!(stack = sgi_malloc(cap * sizeof *stack))) {
		*nomem = 1;
		return 0;
	}
	stack[n++] = from;
	while (n && !found && !*nomem) {
		uint32_t i = stack[--n];
		const struct sgi_node_ver *v = SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, i));
		if (i == target) {
			found = 1;
			break;
		}
		SGI_IDS_EACH(v->parents, p, {
			struct sgi_slot *sl = sgi_pool_slot(&tx->s->pools[SGI_K_NODE], p);
			if (sl->stamp == stamp || *nomem)
				continue;
			sl->stamp = stamp;
			if (n == cap) {
				uint32_t *ns = sgi_realloc(stack, 2 * cap * sizeof *ns);
				if (!ns) {
					*nomem = 1;
					continue;
				}
				stack = ns;
				cap *= 2;
			}
			stack[n++] = p;
		});
	}
	sgi_free(stack);
	return *nomem ? 0 : found;
}

static void swap_ids(struct sgi_ids **slot, struct sgi_ids *nt)
{
	sgi_ids_unref(*slot);
	*slot = nt;
}

/* The key of the relation that is `a_id` in list a and `b_id` in list b
 * (its two ends), searched in the shorter list: a child in a group of 100k
 * children finds its edge in its own list of parents. */
static int rel_find(const struct sgi_ids *a, uint32_t a_id, const struct sgi_ids *b, uint32_t b_id, uint64_t *key)
{
	return sgi_ids_count(a) <= sgi_ids_count(b) ? sgi_ids_find(a, a_id, key) : sgi_ids_find(b, b_id, key);
}

/* Both ends of a new relation, or neither (0; -1 out of memory); a boxed
 * list sums its entries' bounds (children).  The shorter end is copied
 * first, which may fail and changes nothing; the longer one is appended to
 * in place where it can (sgi_ids_push: a transaction adding many children
 * to one group or many users to one primitive copies its path once), which
 * changes it only when it succeeds, and then the copy is swapped in. */
static int rel_add(struct sgi_ids **a, uint32_t a_id, int a_boxed, struct sgi_ids **b, uint32_t b_id, uint64_t key)
{
	struct sgi_ids *ns = NULL;
	if (sgi_ids_count(*a) > sgi_ids_count(*b)) {
		if (sgi_ids_append(*b, b_id, key, 0, &ns))
			return -1;
		if (sgi_ids_push(a, a_id, key, a_boxed)) {
			sgi_ids_unref(ns);
			return -1;
		}
		swap_ids(b, ns);
	} else {
		if (sgi_ids_append(*a, a_id, key, a_boxed, &ns))
			return -1;
		if (sgi_ids_push(b, b_id, key, 0)) {
			sgi_ids_unref(ns);
			return -1;
		}
		swap_ids(a, ns);
	}
	return 0;
}

static int rel_remove(struct sgi_ids **a, struct sgi_ids **b, uint64_t key)
{
	struct sgi_ids *na = NULL, *nb = NULL;
	if (sgi_ids_remove(*a, key, &na) || sgi_ids_remove(*b, key, &nb)) {
		sgi_ids_unref(na);
		return -1;
	}
	swap_ids(a, na);
	swap_ids(b, nb);
	return 0;
}

static sg_status do_add_child(struct sgi_txn *tx, sg_node parent, sg_node child, int merge, const char *fn)
{
	uint32_t pi, ci;
	struct sgi_node_ver *pe, *ce;
	const struct sgi_node_ver *pv, *cv;
	int nomem;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, parent.id, fn, &pi)) ||
	    (st = sgi_w_check(tx, SGI_K_NODE, child.id, fn, &ci)) || (st = sgi_w_lockcheck(tx, pi, fn)) ||
	    (st = sgi_w_lockcheck(tx, ci, fn)))
		return st;
	if (pi == ci)
		return sgi_err(SG_ECYCLE, "%s: a node cannot be its own child", fn);
	pv = SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, pi));
	cv = SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, ci));
	if (merge && sgi_ids_count(cv->parents))
		return sgi_err(SG_EINVAL, "%s: the subgraph to merge is not detached (it has a parent)", fn);
	if (rel_find(pv->children, ci, cv->parents, pi, NULL))
		return sgi_err(SG_EEXIST, "%s: already a child of this parent", fn);
	if (reaches_up(tx, pi, ci, &nomem))
		return sgi_err(SG_ECYCLE, "%s: child is an ancestor of parent", fn);
	if (nomem)
		return sgi_err(SG_ENOMEM, "%s", fn);
	if (!(pe = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, pi))) || !(ce = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, ci))) ||
	    rel_add(&pe->children, ci, 1, &ce->parents, pi, sgi_w_key(tx)))
		return sgi_err(SG_ENOMEM, "%s", fn);
	sgi_w_flag(tx, SGI_K_NODE, pi, SGI_CH_BOUNDS);
	return SG_OK;
}

sg_status sg_node_add_child(sg_scene *s, sg_node parent, sg_node child)
{
	SGI_WRITER(s, do_add_child(tx, parent, child, 0, "sg_node_add_child"));
}

sg_status sg_node_merge(sg_scene *s, sg_node parent, sg_node sub)
{
	SGI_WRITER(s, do_add_child(tx, parent, sub, 1, "sg_node_merge"));
}

static sg_status do_remove_child(struct sgi_txn *tx, sg_node parent, sg_node child)
{
	const char *fn = "sg_node_remove_child";
	uint32_t pi, ci;
	uint64_t key;
	struct sgi_node_ver *pe, *ce;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, parent.id, fn, &pi)) ||
	    (st = sgi_w_check(tx, SGI_K_NODE, child.id, fn, &ci)) || (st = sgi_w_lockcheck(tx, pi, fn)) ||
	    (st = sgi_w_lockcheck(tx, ci, fn)))
		return st;
	if (!rel_find(SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, pi))->children, ci,
	              SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, ci))->parents, pi, &key))
		return sgi_err(SG_ENOENT, "%s: not a child of this parent", fn);
	if (!(pe = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, pi))) || !(ce = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, ci))) ||
	    rel_remove(&pe->children, &ce->parents, key))
		return sgi_err(SG_ENOMEM, "%s", fn);
	sgi_w_flag(tx, SGI_K_NODE, pi, SGI_CH_BOUNDS);
	return SG_OK;
}

sg_status sg_node_remove_child(sg_scene *s, sg_node parent, sg_node child)
{
	SGI_WRITER(s, do_remove_child(tx, parent, child));
}

static sg_status do_prim_rel(struct sgi_txn *tx, sg_node n, sg_prim p, int add)
{
	const char *fn = add ? "sg_node_add_prim" : "sg_node_remove_prim";
	uint32_t ni, pi;
	uint64_t key;
	struct sgi_node_ver *ne;
	struct sgi_prim_ver *pe;
	int has;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, n.id, fn, &ni)) || (st = sgi_w_check(tx, SGI_K_PRIM, p.id, fn, &pi)) ||
	    (st = sgi_w_lockcheck(tx, ni, fn)))
		return st;
	has = rel_find(SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, ni))->prims, pi, SGI_CPRIM(sgi_w_peek(tx, SGI_K_PRIM, pi))->owners,
	               ni, &key);
	if (add && has)
		return sgi_err(SG_EEXIST, "%s: node already holds this primitive", fn);
	if (!add && !has)
		return sgi_err(SG_ENOENT, "%s: node does not hold this primitive", fn);
	if (!(ne = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, ni))) || !(pe = SGI_PRIM(sgi_w_edit(tx, SGI_K_PRIM, pi))) ||
	    (add ? rel_add(&ne->prims, pi, 0, &pe->owners, ni, sgi_w_key(tx)) : rel_remove(&ne->prims, &pe->owners, key)))
		return sgi_err(SG_ENOMEM, "%s", fn);
	sgi_w_flag(tx, SGI_K_NODE, ni, SGI_CH_BOUNDS);
	return SG_OK;
}

sg_status sg_node_add_prim(sg_scene *s, sg_node n, sg_prim p) { SGI_WRITER(s, do_prim_rel(tx, n, p, 1)); }
sg_status sg_node_remove_prim(sg_scene *s, sg_node n, sg_prim p) { SGI_WRITER(s, do_prim_rel(tx, n, p, 0)); }

/* ---------------------------------------------------------- destruction */
/*
 * Detaching: every neighbour gets a new list without the relation to
 * `self` (found by its key).  All lists are built first; only when all
 * exist are they swapped in.
 */
struct detach { int kind, which; uint32_t idx; uint64_t key; struct sgi_ids *nb; };

/* Which id list of a neighbour's writable version names us: a parent's
 * children (0), a child's parents (1), a primitive's owners (2). */
static struct sgi_ids **detach_list(struct sgi_ver *v, int which)
{
	return which == 2 ? &SGI_PRIM(v)->owners : which == 0 ? &SGI_NODE(v)->children : &SGI_NODE(v)->parents;
}

static sg_status plan_detach(struct sgi_txn *tx, int kind, int which, const struct sgi_ids *t, struct detach *d,
                             size_t *n)
{
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	uint32_t i;
	sgi_ids_it_init(&it, t);
	while ((l = sgi_ids_it_next(&it)))
		for (i = 0; i < l->n; i++) {
			uint32_t o = sgi_ids_leaf(l)[i];
			if (!sgi_w_edit(tx, kind, o))
				return SG_ENOMEM;
			d[*n].kind = kind;
			d[*n].which = which;
			d[*n].idx = o;
			d[*n].key = sgi_ids_leaf_keys(l)[i];
			d[*n].nb = NULL;
			(*n)++;
		}
	return SG_OK;
}

static sg_status do_node_destroy(struct sgi_txn *tx, sg_node n)
{
	const char *fn = "sg_node_destroy";
	uint32_t idx;
	const struct sgi_node_ver *v;
	struct sgi_ids *par, *chi, *pri;
	struct detach *d = NULL;
	size_t nd = 0, total, i;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, n.id, fn, &idx)))
		return st;
	if (sgi_w_holds_lock(tx, idx))
		return sgi_err(SG_EBUSY, "%s: the calling thread holds the node's lock; unlock it first", fn);
	if ((st = sgi_w_lockcheck(tx, idx, fn)))
		return st;
	v = SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, idx));
	/* Destroying edits every parent's and child's version (their lists
	 * lose us), so their locks count as add_child's and prim_destroy's
	 * do; checking only our own let another thread change a locked
	 * node's children under its holder.  Before any edit, so that an
	 * implicit call may still wait and start over. */
	SGI_IDS_EACH(v->parents, p, {
		if ((st = sgi_w_lockcheck(tx, p, fn)))
			return st;
	});
	SGI_IDS_EACH(v->children, c, {
		if ((st = sgi_w_lockcheck(tx, c, fn)))
			return st;
	});
	par = sgi_ids_ref(v->parents);
	chi = sgi_ids_ref(v->children);
	pri = sgi_ids_ref(v->prims);
	total = sgi_ids_count(par) + sgi_ids_count(chi) + sgi_ids_count(pri);
	if (total && !(d = sgi_calloc(total, sizeof *d))) {
		st = SG_ENOMEM;
		goto out;
	}
	if ((st = plan_detach(tx, SGI_K_NODE, 0, par, d, &nd)) || (st = plan_detach(tx, SGI_K_NODE, 1, chi, d, &nd)) ||
	    (st = plan_detach(tx, SGI_K_PRIM, 2, pri, d, &nd)))
		goto out;
	for (i = 0; i < nd; i++) {
		struct sgi_ver *e = sgi_w_edit(tx, d[i].kind, d[i].idx);
		if (sgi_ids_remove(*detach_list(e, d[i].which), d[i].key, &d[i].nb)) {
			st = SG_ENOMEM;
			goto out;
		}
	}
	if ((st = sgi_w_kill(tx, SGI_K_NODE, idx)))
		goto out;
	/* Nothing can fail from here. */
	for (i = 0; i < nd; i++) {
		swap_ids(detach_list(sgi_w_edit(tx, d[i].kind, d[i].idx), d[i].which), d[i].nb);
		d[i].nb = NULL;
		if (d[i].which == 0)
			sgi_w_flag(tx, SGI_K_NODE, d[i].idx, SGI_CH_BOUNDS);
	}
out:
	for (i = 0; i < nd; i++)
		sgi_ids_unref(d[i].nb);
	sgi_free(d);
	sgi_ids_unref(par);
	sgi_ids_unref(chi);
	sgi_ids_unref(pri);
	return st == SG_ENOMEM ? sgi_err(st, "%s", fn) : st;
}

sg_status sg_node_destroy(sg_scene *s, sg_node n) { SGI_WRITER(s, do_node_destroy(tx, n)); }

/* ------------------------------------------------------------- getters */
static sg_status copy_ids(struct sgi_rd *rd, int kind, const struct sgi_ids *ids, uint64_t *out, size_t cap,
                          size_t *count)
{
	size_t i = 0;
	if (!count)
		return sgi_err(SG_EINVAL, "count is NULL");
	if (cap && !out)
		return sgi_err(SG_EINVAL, "out is NULL with cap > 0");
	SGI_IDS_EACH(ids, x, {
		if (i >= cap)
			break;
		out[i++] = sgi_r_handle(rd, kind, x);
	});
	*count = sgi_ids_count(ids);
	return SG_OK;
}

sg_status sg_node_get_children(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count)
{
	SGI_READER(s, n, "sg_node_get_children",
	          st_ = copy_ids(&rd, SGI_K_NODE, nv->children, (uint64_t *)out, cap, count));
}

sg_status sg_node_get_parents(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count)
{
	SGI_READER(s, n, "sg_node_get_parents",
	          st_ = copy_ids(&rd, SGI_K_NODE, nv->parents, (uint64_t *)out, cap, count));
}

sg_status sg_node_get_prims(sg_scene *s, sg_node n, sg_prim *out, size_t cap, size_t *count)
{
	SGI_READER(s, n, "sg_node_get_prims", st_ = copy_ids(&rd, SGI_K_PRIM, nv->prims, (uint64_t *)out, cap, count));
}

sg_status sg_node_get_name(sg_scene *s, sg_node n, char *buf, size_t cap)
{
	if (!buf || !cap)
		return sgi_err(SG_EINVAL, "sg_node_get_name: no buffer");
	SGI_READER(s, n, "sg_node_get_name", {
		const char *name = sgi_node_ext(nv)->name;
		size_t len = strlen(name);
		if (len >= cap)
			st_ = sgi_err(SG_EINVAL, "sg_node_get_name: buffer too small");
		else
			memcpy(buf, name, len + 1);
	});
}

sg_status sg_node_get_local_matrix(sg_scene *s, sg_node n, float out[16])
{
	if (!out)
		return sgi_err(SG_EINVAL, "sg_node_get_local_matrix: out is NULL");
	float tmp[16];
	SGI_READER(s, n, "sg_node_get_local_matrix", memcpy(out, sgi_node_local(nv, tmp), sizeof tmp));
}

sg_status sg_node_get_bounds(sg_scene *s, sg_node n, sg_bounds *out)
{
	if (!out)
		return sgi_err(SG_EINVAL, "sg_node_get_bounds: out is NULL");
	SGI_READER(s, n, "sg_node_get_bounds", {
		memcpy(out->min, nv->bmin, sizeof out->min);
		memcpy(out->max, nv->bmax, sizeof out->max);
		out->radius = sgi_node_sphere(nv, out->center);
		out->empty = nv->empty;
	});
}

sg_status sg_node_get_mask(sg_scene *s, sg_node n, uint32_t *mask)
{
	if (!mask)
		return sgi_err(SG_EINVAL, "sg_node_get_mask: mask is NULL");
	SGI_READER(s, n, "sg_node_get_mask", *mask = nv->mask);
}

sg_status sg_node_get_kind(sg_scene *s, sg_node n, sg_node_kind *kind)
{
	if (!kind)
		return sgi_err(SG_EINVAL, "sg_node_get_kind: kind is NULL");
	SGI_READER(s, n, "sg_node_get_kind", *kind = (sg_node_kind)nv->kind);
}

sg_status sg_node_get_user(sg_scene *s, sg_node n, uint64_t *value)
{
	if (!value)
		return sgi_err(SG_EINVAL, "sg_node_get_user: value is NULL");
	SGI_READER(s, n, "sg_node_get_user", *value = sgi_node_ext(nv)->user);
}

/* ------------------------------------------------------------- setters */
/* Edits one node with `body` (e: the writable version) and flags `ch`. */
#define NODE_SETTER(s, n, fn, ch, ...)                                      \
	SGI_WRITER_BODY(s, {                                                 \
		uint32_t idx_;                                              \
		struct sgi_node_ver *e;                                      \
		st_ = edit_node(tx, (n), (fn), &idx_, &e);                  \
		if (!st_) {                                                 \
			__VA_ARGS__;                                        \
			sgi_w_flag(tx, SGI_K_NODE, idx_, (ch));               \
		}                                                           \
	})
/* The same for the out-of-line fields (x: the writable sgi_node_ext). */
#define EXT_SETTER(s, n, fn, ch, ...)                                       \
	SGI_WRITER_BODY(s, {                                                 \
		uint32_t idx_;                                              \
		struct sgi_node_ver *e;                                      \
		struct sgi_node_ext *x = NULL;                               \
		st_ = edit_node(tx, (n), (fn), &idx_, &e);                  \
		if (!st_ && !(x = sgi_node_ext_mut(e)))                      \
			st_ = sgi_err(SG_ENOMEM, "%s", fn);                  \
		if (!st_) {                                                 \
			__VA_ARGS__;                                        \
			sgi_w_flag(tx, SGI_K_NODE, idx_, (ch));               \
		}                                                           \
	})

sg_status sg_node_set_name(sg_scene *s, sg_node n, const char *name)
{
	size_t len;
	if (!name || (len = strlen(name)) >= SG_NAME_MAX)
		return sgi_err(SG_EINVAL, "sg_node_set_name: name is NULL or longer than %d bytes", SG_NAME_MAX - 1);
	EXT_SETTER(s, n, "sg_node_set_name", 0, memcpy(x->name, name, len + 1));
}

static int finite_n(const float *v, int n)
{
	int i;
	for (i = 0; i < n; i++)
		if (!isfinite(v[i]))
			return 0;
	return 1;
}

sg_status sg_node_set_matrix(sg_scene *s, sg_node n, const float m[16])
{
	if (!m || !finite_n(m, 16))
		return sgi_err(SG_EINVAL, "sg_node_set_matrix: matrix is NULL or not finite");
	EXT_SETTER(s, n, "sg_node_set_matrix", SGI_CH_XFORM, {
		memcpy(x->m, m, sizeof x->m);
		sgi_node_compose_local(e);
	});
}

sg_status sg_node_set_translate(sg_scene *s, sg_node n, const float t[3])
{
	if (!t || !finite_n(t, 3))
		return sgi_err(SG_EINVAL, "sg_node_set_translate: vector is NULL or not finite");
	SGI_WRITER_BODY(s, {
		uint32_t idx_;
		struct sgi_node_ver *e;
		struct sgi_node_ext *x = NULL;
		st_ = edit_node(tx, n, "sg_node_set_translate", &idx_, &e);
		/* A node with no block keeps its translation in col (internal.h). */
		if (!st_ && e->ext && !(x = sgi_node_ext_mut(e)))
			st_ = sgi_err(SG_ENOMEM, "sg_node_set_translate");
		if (!st_) {
			memcpy(x ? x->t : e->col, t, sizeof x->t);
			sgi_node_compose_local(e);
			sgi_w_flag(tx, SGI_K_NODE, idx_, SGI_CH_XFORM);
		}
	});
}

sg_status sg_node_set_rotate_quat(sg_scene *s, sg_node n, const float q[4])
{
	float len;
	if (!q || !finite_n(q, 4) || (len = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])) < 1e-8f)
		return sgi_err(SG_EINVAL, "sg_node_set_rotate_quat: quaternion is NULL, zero or not finite");
	EXT_SETTER(s, n, "sg_node_set_rotate_quat", SGI_CH_XFORM, {
		int i;
		for (i = 0; i < 4; i++)
			x->r[i] = q[i] / len;
		sgi_node_compose_local(e);
	});
}

sg_status sg_node_set_rotate(sg_scene *s, sg_node n, float angle, const float axis[3])
{
	float len, q[4], sn;
	if (!axis || !finite_n(axis, 3) || !isfinite(angle) ||
	    (len = sqrtf(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])) < 1e-8f)
		return sgi_err(SG_EINVAL, "sg_node_set_rotate: axis is NULL, zero or not finite");
	sn = sinf(angle * 0.5f) / len;
	q[0] = axis[0] * sn;
	q[1] = axis[1] * sn;
	q[2] = axis[2] * sn;
	q[3] = cosf(angle * 0.5f);
	return sg_node_set_rotate_quat(s, n, q);
}

sg_status sg_node_set_scale(sg_scene *s, sg_node n, const float sc[3])
{
	if (!sc || !finite_n(sc, 3))
		return sgi_err(SG_EINVAL, "sg_node_set_scale: vector is NULL or not finite");
	EXT_SETTER(s, n, "sg_node_set_scale", SGI_CH_XFORM, {
		memcpy(x->sc, sc, sizeof x->sc);
		sgi_node_compose_local(e);
	});
}

sg_status sg_node_set_mask(sg_scene *s, sg_node n, uint32_t mask)
{
	if (mask & ~(uint32_t)(SG_PASS_ALL | SG_CHANNEL_BOTH))
		return sgi_err(SG_EINVAL, "sg_node_set_mask: unknown bits 0x%x", mask & ~(uint32_t)(SG_PASS_ALL | SG_CHANNEL_BOTH));
	NODE_SETTER(s, n, "sg_node_set_mask", 0, e->mask = mask);
}

sg_status sg_node_set_switch(sg_scene *s, sg_node n, int index)
{
	if (index < -1)
		return sgi_err(SG_EINVAL, "sg_node_set_switch: index %d < -1", index);
	EXT_SETTER(s, n, "sg_node_set_switch", 0, {
		e->kind = SG_NODE_SWITCH;
		x->switch_index = index;
	});
}

sg_status sg_node_set_lod(sg_scene *s, sg_node n, sg_lod_mode mode, const float *t, int count)
{
	int i;
	if ((mode != SG_LOD_DISTANCE && mode != SG_LOD_PIXELS) || !t || count < 1 || count > SG_LOD_MAX)
		return sgi_err(SG_EINVAL, "sg_node_set_lod: bad mode, thresholds or count");
	for (i = 0; i < count; i++) {
		if (!isfinite(t[i]) || t[i] <= 0 ||
		    (i && (mode == SG_LOD_DISTANCE ? t[i] <= t[i - 1] : t[i] >= t[i - 1])))
			return sgi_err(SG_EINVAL, "sg_node_set_lod: thresholds must be > 0 and strictly %s",
			              mode == SG_LOD_DISTANCE ? "increasing" : "decreasing");
	}
	EXT_SETTER(s, n, "sg_node_set_lod", 0, {
		e->kind = SG_NODE_LOD;
		e->lod_mode = (uint8_t)mode;
		x->lod_count = (uint8_t)count;
		memcpy(x->lod, t, (size_t)count * sizeof *t);
	});
}

sg_status sg_node_set_group(sg_scene *s, sg_node n)
{
	NODE_SETTER(s, n, "sg_node_set_group", 0, e->kind = SG_NODE_GROUP);
}

sg_status sg_node_set_user(sg_scene *s, sg_node n, uint64_t value)
{
	EXT_SETTER(s, n, "sg_node_set_user", 0, x->user = value);
}
