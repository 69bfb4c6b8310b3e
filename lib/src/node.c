/*
 * node.c — node calls of the component manager: creation, destruction,
 * topology (paper 4.4), attributes, node locks.
 */
#include <math.h>
#include <stdlib.h>

#include "write.h"

static sg_status edit_node(struct sg_txn *tx, sg_node n, const char *fn, uint32_t *idx,
                           struct sg_node_ver **out)
{
	sg_status st;
	if ((st = sg_w_check(tx, SG_K_NODE, n.id, fn, idx)) || (st = sg_w_lockcheck(tx, *idx, fn)))
		return st;
	if (!(*out = NODE(sg_w_edit(tx, SG_K_NODE, *idx))))
		return sg_err(SG_ENOMEM, "%s", fn);
	return SG_OK;
}

static sg_status get_node(struct sg_rd *rd, sg_node n, const char *fn, const struct sg_node_ver **out)
{
	const struct sg_ver *v;
	sg_status st = sg_r_get(rd, SG_K_NODE, n.id, fn, &v);
	if (!st)
		*out = CNODE(v);
	return st;
}

/* Runs a getter body between sg_r_enter and sg_r_leave. */
#define SG_READER(s, n, fn, ...)                                            \
	do {                                                                \
		struct sg_rd rd;                                            \
		const struct sg_node_ver *nv;                               \
		sg_status st_ = sg_r_enter((s), (fn), &rd);                 \
		if (st_)                                                    \
			return st_;                                         \
		if (!(st_ = get_node(&rd, (n), (fn), &nv))) {               \
			__VA_ARGS__;                                        \
		}                                                           \
		sg_r_leave(&rd);                                            \
		return st_;                                                 \
	} while (0)

/* ------------------------------------------------------------ creation */
static sg_status do_create(struct sg_txn *tx, sg_node *out)
{
	uint32_t idx;
	struct sg_ver *v;
	sg_status st = sg_w_create(tx, SG_K_NODE, &idx, &v);
	if (st == SG_EFULL)
		return sg_err(st, "sg_node_create: node pool is full");
	if (st)
		return sg_err(st, "sg_node_create");
	out->id = sg_w_handle(tx, SG_K_NODE, idx);
	return SG_OK;
}

sg_status sg_node_create(sg_scene *s, sg_node *out)
{
	if (!out)
		return sg_err(SG_EINVAL, "sg_node_create: out is NULL");
	SG_WRITER(s, do_create(tx, out));
}

/* ------------------------------------------------------------ topology */
/* Is `target` an ancestor of `from` (or `from` itself)?  Walks parents
 * upward with a stamp, so shared ancestors are visited once. */
static int reaches_up(struct sg_txn *tx, uint32_t from, uint32_t target, int *nomem)
{
	uint32_t *stack, n = 0, cap = 64;
	uint64_t stamp = ++tx->s->stamp;
	int found = 0;
	*nomem = 0;
	if (!(stack = sg_malloc(cap * sizeof *stack))) {
		*nomem = 1;
		return 0;
	}
	stack[n++] = from;
	while (n && !found && !*nomem) {
		uint32_t i = stack[--n];
		const struct sg_node_ver *v = CNODE(sg_w_peek(tx, SG_K_NODE, i));
		if (i == target) {
			found = 1;
			break;
		}
		SG_IDS_EACH(v->parents, p, {
			struct sg_slot *sl = sg_pool_slot(&tx->s->pools[SG_K_NODE], p);
			if (sl->stamp == stamp || *nomem)
				continue;
			sl->stamp = stamp;
			if (n == cap) {
				uint32_t *ns = sg_realloc(stack, 2 * cap * sizeof *ns);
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
	sg_free(stack);
	return *nomem ? 0 : found;
}

static void swap_ids(struct sg_ids **slot, struct sg_ids *nt)
{
	sg_ids_unref(*slot);
	*slot = nt;
}

/* The key of the relation that is `a_id` in list a and `b_id` in list b
 * (its two ends), searched in the shorter list: a child in a group of 100k
 * children finds its edge in its own list of parents. */
static int rel_find(const struct sg_ids *a, uint32_t a_id, const struct sg_ids *b, uint32_t b_id, uint64_t *key)
{
	return sg_ids_count(a) <= sg_ids_count(b) ? sg_ids_find(a, a_id, key) : sg_ids_find(b, b_id, key);
}

/* Both ends of a new relation, or neither (0; -1 out of memory); a boxed
 * list sums its entries' bounds (children). */
static int rel_add(struct sg_ids **a, uint32_t a_id, int a_boxed, struct sg_ids **b, uint32_t b_id, uint64_t key)
{
	struct sg_ids *na = NULL, *nb = NULL;
	if (sg_ids_append(*a, a_id, key, a_boxed, &na) || sg_ids_append(*b, b_id, key, 0, &nb)) {
		sg_ids_unref(na);
		return -1;
	}
	swap_ids(a, na);
	swap_ids(b, nb);
	return 0;
}

static int rel_remove(struct sg_ids **a, struct sg_ids **b, uint64_t key)
{
	struct sg_ids *na = NULL, *nb = NULL;
	if (sg_ids_remove(*a, key, &na) || sg_ids_remove(*b, key, &nb)) {
		sg_ids_unref(na);
		return -1;
	}
	swap_ids(a, na);
	swap_ids(b, nb);
	return 0;
}

static sg_status do_add_child(struct sg_txn *tx, sg_node parent, sg_node child, int merge, const char *fn)
{
	uint32_t pi, ci;
	struct sg_node_ver *pe, *ce;
	const struct sg_node_ver *pv, *cv;
	int nomem;
	sg_status st;
	if ((st = sg_w_check(tx, SG_K_NODE, parent.id, fn, &pi)) ||
	    (st = sg_w_check(tx, SG_K_NODE, child.id, fn, &ci)) || (st = sg_w_lockcheck(tx, pi, fn)) ||
	    (st = sg_w_lockcheck(tx, ci, fn)))
		return st;
	if (pi == ci)
		return sg_err(SG_ECYCLE, "%s: a node cannot be its own child", fn);
	pv = CNODE(sg_w_peek(tx, SG_K_NODE, pi));
	cv = CNODE(sg_w_peek(tx, SG_K_NODE, ci));
	if (merge && sg_ids_count(cv->parents))
		return sg_err(SG_EINVAL, "%s: the subgraph to merge is not detached (it has a parent)", fn);
	if (rel_find(pv->children, ci, cv->parents, pi, NULL))
		return sg_err(SG_EEXIST, "%s: already a child of this parent", fn);
	if (reaches_up(tx, pi, ci, &nomem))
		return sg_err(SG_ECYCLE, "%s: child is an ancestor of parent", fn);
	if (nomem)
		return sg_err(SG_ENOMEM, "%s", fn);
	if (!(pe = NODE(sg_w_edit(tx, SG_K_NODE, pi))) || !(ce = NODE(sg_w_edit(tx, SG_K_NODE, ci))) ||
	    rel_add(&pe->children, ci, 1, &ce->parents, pi, sg_w_key(tx)))
		return sg_err(SG_ENOMEM, "%s", fn);
	sg_w_flag(tx, SG_K_NODE, pi, SG_CH_BOUNDS);
	return SG_OK;
}

sg_status sg_node_add_child(sg_scene *s, sg_node parent, sg_node child)
{
	SG_WRITER(s, do_add_child(tx, parent, child, 0, "sg_node_add_child"));
}

sg_status sg_node_merge(sg_scene *s, sg_node parent, sg_node sub)
{
	SG_WRITER(s, do_add_child(tx, parent, sub, 1, "sg_node_merge"));
}

static sg_status do_remove_child(struct sg_txn *tx, sg_node parent, sg_node child)
{
	const char *fn = "sg_node_remove_child";
	uint32_t pi, ci;
	uint64_t key;
	struct sg_node_ver *pe, *ce;
	sg_status st;
	if ((st = sg_w_check(tx, SG_K_NODE, parent.id, fn, &pi)) ||
	    (st = sg_w_check(tx, SG_K_NODE, child.id, fn, &ci)) || (st = sg_w_lockcheck(tx, pi, fn)) ||
	    (st = sg_w_lockcheck(tx, ci, fn)))
		return st;
	if (!rel_find(CNODE(sg_w_peek(tx, SG_K_NODE, pi))->children, ci,
	              CNODE(sg_w_peek(tx, SG_K_NODE, ci))->parents, pi, &key))
		return sg_err(SG_ENOENT, "%s: not a child of this parent", fn);
	if (!(pe = NODE(sg_w_edit(tx, SG_K_NODE, pi))) || !(ce = NODE(sg_w_edit(tx, SG_K_NODE, ci))) ||
	    rel_remove(&pe->children, &ce->parents, key))
		return sg_err(SG_ENOMEM, "%s", fn);
	sg_w_flag(tx, SG_K_NODE, pi, SG_CH_BOUNDS);
	return SG_OK;
}

sg_status sg_node_remove_child(sg_scene *s, sg_node parent, sg_node child)
{
	SG_WRITER(s, do_remove_child(tx, parent, child));
}

static sg_status do_prim_rel(struct sg_txn *tx, sg_node n, sg_prim p, int add)
{
	const char *fn = add ? "sg_node_add_prim" : "sg_node_remove_prim";
	uint32_t ni, pi;
	uint64_t key;
	struct sg_node_ver *ne;
	struct sg_prim_ver *pe;
	int has;
	sg_status st;
	if ((st = sg_w_check(tx, SG_K_NODE, n.id, fn, &ni)) || (st = sg_w_check(tx, SG_K_PRIM, p.id, fn, &pi)) ||
	    (st = sg_w_lockcheck(tx, ni, fn)))
		return st;
	has = rel_find(CNODE(sg_w_peek(tx, SG_K_NODE, ni))->prims, pi, CPRIM(sg_w_peek(tx, SG_K_PRIM, pi))->owners,
	               ni, &key);
	if (add && has)
		return sg_err(SG_EEXIST, "%s: node already holds this primitive", fn);
	if (!add && !has)
		return sg_err(SG_ENOENT, "%s: node does not hold this primitive", fn);
	if (!(ne = NODE(sg_w_edit(tx, SG_K_NODE, ni))) || !(pe = PRIM(sg_w_edit(tx, SG_K_PRIM, pi))) ||
	    (add ? rel_add(&ne->prims, pi, 0, &pe->owners, ni, sg_w_key(tx)) : rel_remove(&ne->prims, &pe->owners, key)))
		return sg_err(SG_ENOMEM, "%s", fn);
	sg_w_flag(tx, SG_K_NODE, ni, SG_CH_BOUNDS);
	return SG_OK;
}

sg_status sg_node_add_prim(sg_scene *s, sg_node n, sg_prim p) { SG_WRITER(s, do_prim_rel(tx, n, p, 1)); }
sg_status sg_node_remove_prim(sg_scene *s, sg_node n, sg_prim p) { SG_WRITER(s, do_prim_rel(tx, n, p, 0)); }

/* ---------------------------------------------------------- destruction */
/*
 * Detaching: every neighbour gets a new list without the relation to
 * `self` (found by its key).  All lists are built first; only when all
 * exist are they swapped in.
 */
struct detach { int kind, which; uint32_t idx; uint64_t key; struct sg_ids *nb; };

/* Which id list of a neighbour's writable version names us: a parent's
 * children (0), a child's parents (1), a primitive's owners (2). */
static struct sg_ids **detach_list(struct sg_ver *v, int which)
{
	return which == 2 ? &PRIM(v)->owners : which == 0 ? &NODE(v)->children : &NODE(v)->parents;
}

static sg_status plan_detach(struct sg_txn *tx, int kind, int which, const struct sg_ids *t, struct detach *d,
                             size_t *n)
{
	struct sg_ids_it it;
	const struct sg_ids *l;
	uint32_t i;
	sg_ids_it_init(&it, t);
	while ((l = sg_ids_it_next(&it)))
		for (i = 0; i < l->n; i++) {
			uint32_t o = sg_ids_leaf(l)[i];
			if (!sg_w_edit(tx, kind, o))
				return SG_ENOMEM;
			d[*n].kind = kind;
			d[*n].which = which;
			d[*n].idx = o;
			d[*n].key = sg_ids_leaf_keys(l)[i];
			d[*n].nb = NULL;
			(*n)++;
		}
	return SG_OK;
}

static sg_status do_node_destroy(struct sg_txn *tx, sg_node n)
{
	const char *fn = "sg_node_destroy";
	uint32_t idx;
	const struct sg_node_ver *v;
	struct sg_ids *par, *chi, *pri;
	struct detach *d = NULL;
	size_t nd = 0, total, i;
	sg_status st;
	if ((st = sg_w_check(tx, SG_K_NODE, n.id, fn, &idx)))
		return st;
	if (sg_w_holds_lock(tx, idx))
		return sg_err(SG_EBUSY, "%s: the calling thread holds the node's lock; unlock it first", fn);
	if ((st = sg_w_lockcheck(tx, idx, fn)))
		return st;
	v = CNODE(sg_w_peek(tx, SG_K_NODE, idx));
	/* Destroying edits every parent's and child's version (their lists
	 * lose us), so their locks count as add_child's and prim_destroy's
	 * do; checking only our own let another thread change a locked
	 * node's children under its holder.  Before any edit, so that an
	 * implicit call may still wait and start over. */
	SG_IDS_EACH(v->parents, p, {
		if ((st = sg_w_lockcheck(tx, p, fn)))
			return st;
	});
	SG_IDS_EACH(v->children, c, {
		if ((st = sg_w_lockcheck(tx, c, fn)))
			return st;
	});
	par = sg_ids_ref(v->parents);
	chi = sg_ids_ref(v->children);
	pri = sg_ids_ref(v->prims);
	total = sg_ids_count(par) + sg_ids_count(chi) + sg_ids_count(pri);
	if (total && !(d = sg_calloc(total, sizeof *d))) {
		st = SG_ENOMEM;
		goto out;
	}
	if ((st = plan_detach(tx, SG_K_NODE, 0, par, d, &nd)) || (st = plan_detach(tx, SG_K_NODE, 1, chi, d, &nd)) ||
	    (st = plan_detach(tx, SG_K_PRIM, 2, pri, d, &nd)))
		goto out;
	for (i = 0; i < nd; i++) {
		struct sg_ver *e = sg_w_edit(tx, d[i].kind, d[i].idx);
		if (sg_ids_remove(*detach_list(e, d[i].which), d[i].key, &d[i].nb)) {
			st = SG_ENOMEM;
			goto out;
		}
	}
	if ((st = sg_w_kill(tx, SG_K_NODE, idx)))
		goto out;
	/* Nothing can fail from here. */
	for (i = 0; i < nd; i++) {
		swap_ids(detach_list(sg_w_edit(tx, d[i].kind, d[i].idx), d[i].which), d[i].nb);
		d[i].nb = NULL;
		if (d[i].which == 0)
			sg_w_flag(tx, SG_K_NODE, d[i].idx, SG_CH_BOUNDS);
	}
out:
	for (i = 0; i < nd; i++)
		sg_ids_unref(d[i].nb);
	sg_free(d);
	sg_ids_unref(par);
	sg_ids_unref(chi);
	sg_ids_unref(pri);
	return st == SG_ENOMEM ? sg_err(st, "%s", fn) : st;
}

sg_status sg_node_destroy(sg_scene *s, sg_node n) { SG_WRITER(s, do_node_destroy(tx, n)); }

/* ------------------------------------------------------------- getters */
static sg_status copy_ids(struct sg_rd *rd, int kind, const struct sg_ids *ids, uint64_t *out, size_t cap,
                          size_t *count)
{
	size_t i = 0;
	if (!count)
		return sg_err(SG_EINVAL, "count is NULL");
	if (cap && !out)
		return sg_err(SG_EINVAL, "out is NULL with cap > 0");
	SG_IDS_EACH(ids, x, {
		if (i >= cap)
			break;
		out[i++] = sg_r_handle(rd, kind, x);
	});
	*count = sg_ids_count(ids);
	return SG_OK;
}

sg_status sg_node_get_children(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count)
{
	SG_READER(s, n, "sg_node_get_children",
	          st_ = copy_ids(&rd, SG_K_NODE, nv->children, (uint64_t *)out, cap, count));
}

sg_status sg_node_get_parents(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count)
{
	SG_READER(s, n, "sg_node_get_parents",
	          st_ = copy_ids(&rd, SG_K_NODE, nv->parents, (uint64_t *)out, cap, count));
}

sg_status sg_node_get_prims(sg_scene *s, sg_node n, sg_prim *out, size_t cap, size_t *count)
{
	SG_READER(s, n, "sg_node_get_prims", st_ = copy_ids(&rd, SG_K_PRIM, nv->prims, (uint64_t *)out, cap, count));
}

sg_status sg_node_get_name(sg_scene *s, sg_node n, char *buf, size_t cap)
{
	if (!buf || !cap)
		return sg_err(SG_EINVAL, "sg_node_get_name: no buffer");
	SG_READER(s, n, "sg_node_get_name", {
		const char *name = sg_node_ext(nv)->name;
		size_t len = strlen(name);
		if (len >= cap)
			st_ = sg_err(SG_EINVAL, "sg_node_get_name: buffer too small");
		else
			memcpy(buf, name, len + 1);
	});
}

sg_status sg_node_get_local_matrix(sg_scene *s, sg_node n, float out[16])
{
	if (!out)
		return sg_err(SG_EINVAL, "sg_node_get_local_matrix: out is NULL");
	SG_READER(s, n, "sg_node_get_local_matrix", memcpy(out, nv->local, sizeof nv->local));
}

sg_status sg_node_get_bounds(sg_scene *s, sg_node n, sg_bounds *out)
{
	if (!out)
		return sg_err(SG_EINVAL, "sg_node_get_bounds: out is NULL");
	SG_READER(s, n, "sg_node_get_bounds", {
		memcpy(out->min, nv->box.min, sizeof out->min);
		memcpy(out->max, nv->box.max, sizeof out->max);
		memcpy(out->center, nv->center, sizeof out->center);
		out->radius = nv->radius;
		out->empty = nv->box.empty;
	});
}

sg_status sg_node_get_mask(sg_scene *s, sg_node n, uint32_t *mask)
{
	if (!mask)
		return sg_err(SG_EINVAL, "sg_node_get_mask: mask is NULL");
	SG_READER(s, n, "sg_node_get_mask", *mask = nv->mask);
}

sg_status sg_node_get_kind(sg_scene *s, sg_node n, sg_node_kind *kind)
{
	if (!kind)
		return sg_err(SG_EINVAL, "sg_node_get_kind: kind is NULL");
	SG_READER(s, n, "sg_node_get_kind", *kind = (sg_node_kind)nv->kind);
}

sg_status sg_node_get_user(sg_scene *s, sg_node n, uint64_t *value)
{
	if (!value)
		return sg_err(SG_EINVAL, "sg_node_get_user: value is NULL");
	SG_READER(s, n, "sg_node_get_user", *value = sg_node_ext(nv)->user);
}

/* ------------------------------------------------------------- setters */
/* Edits one node with `body` (e: the writable version) and flags `ch`. */
#define NODE_SETTER(s, n, fn, ch, ...)                                      \
	SG_WRITER_BODY(s, {                                                 \
		uint32_t idx_;                                              \
		struct sg_node_ver *e;                                      \
		st_ = edit_node(tx, (n), (fn), &idx_, &e);                  \
		if (!st_) {                                                 \
			__VA_ARGS__;                                        \
			sg_w_flag(tx, SG_K_NODE, idx_, (ch));               \
		}                                                           \
	})
/* The same for the out-of-line fields (x: the writable sg_node_ext). */
#define EXT_SETTER(s, n, fn, ch, ...)                                       \
	SG_WRITER_BODY(s, {                                                 \
		uint32_t idx_;                                              \
		struct sg_node_ver *e;                                      \
		struct sg_node_ext *x = NULL;                               \
		st_ = edit_node(tx, (n), (fn), &idx_, &e);                  \
		if (!st_ && !(x = sg_node_ext_mut(e)))                      \
			st_ = sg_err(SG_ENOMEM, "%s", fn);                  \
		if (!st_) {                                                 \
			__VA_ARGS__;                                        \
			sg_w_flag(tx, SG_K_NODE, idx_, (ch));               \
		}                                                           \
	})

sg_status sg_node_set_name(sg_scene *s, sg_node n, const char *name)
{
	size_t len;
	if (!name || (len = strlen(name)) >= SG_NAME_MAX)
		return sg_err(SG_EINVAL, "sg_node_set_name: name is NULL or longer than %d bytes", SG_NAME_MAX - 1);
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
		return sg_err(SG_EINVAL, "sg_node_set_matrix: matrix is NULL or not finite");
	EXT_SETTER(s, n, "sg_node_set_matrix", SG_CH_XFORM, {
		memcpy(x->m, m, sizeof x->m);
		sg_node_compose_local(e);
	});
}

sg_status sg_node_set_translate(sg_scene *s, sg_node n, const float t[3])
{
	if (!t || !finite_n(t, 3))
		return sg_err(SG_EINVAL, "sg_node_set_translate: vector is NULL or not finite");
	SG_WRITER_BODY(s, {
		uint32_t idx_;
		struct sg_node_ver *e;
		struct sg_node_ext *x = NULL;
		st_ = edit_node(tx, n, "sg_node_set_translate", &idx_, &e);
		/* A node with no block keeps its translation in local (internal.h). */
		if (!st_ && e->ext && !(x = sg_node_ext_mut(e)))
			st_ = sg_err(SG_ENOMEM, "sg_node_set_translate");
		if (!st_) {
			memcpy(x ? x->t : e->local + 12, t, sizeof x->t);
			sg_node_compose_local(e);
			sg_w_flag(tx, SG_K_NODE, idx_, SG_CH_XFORM);
		}
	});
}

sg_status sg_node_set_rotate_quat(sg_scene *s, sg_node n, const float q[4])
{
	float len;
	if (!q || !finite_n(q, 4) || (len = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])) < 1e-8f)
		return sg_err(SG_EINVAL, "sg_node_set_rotate_quat: quaternion is NULL, zero or not finite");
	EXT_SETTER(s, n, "sg_node_set_rotate_quat", SG_CH_XFORM, {
		int i;
		for (i = 0; i < 4; i++)
			x->r[i] = q[i] / len;
		sg_node_compose_local(e);
	});
}

sg_status sg_node_set_rotate(sg_scene *s, sg_node n, float angle, const float axis[3])
{
	float len, q[4], sn;
	if (!axis || !finite_n(axis, 3) || !isfinite(angle) ||
	    (len = sqrtf(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])) < 1e-8f)
		return sg_err(SG_EINVAL, "sg_node_set_rotate: axis is NULL, zero or not finite");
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
		return sg_err(SG_EINVAL, "sg_node_set_scale: vector is NULL or not finite");
	EXT_SETTER(s, n, "sg_node_set_scale", SG_CH_XFORM, {
		memcpy(x->sc, sc, sizeof x->sc);
		sg_node_compose_local(e);
	});
}

sg_status sg_node_set_mask(sg_scene *s, sg_node n, uint32_t mask)
{
	if (mask & ~(uint32_t)(SG_PASS_ALL | SG_CHANNEL_BOTH))
		return sg_err(SG_EINVAL, "sg_node_set_mask: unknown bits 0x%x", mask & ~(uint32_t)(SG_PASS_ALL | SG_CHANNEL_BOTH));
	NODE_SETTER(s, n, "sg_node_set_mask", 0, e->mask = mask);
}

sg_status sg_node_set_switch(sg_scene *s, sg_node n, int index)
{
	if (index < -1)
		return sg_err(SG_EINVAL, "sg_node_set_switch: index %d < -1", index);
	EXT_SETTER(s, n, "sg_node_set_switch", 0, {
		e->kind = SG_NODE_SWITCH;
		x->switch_index = index;
	});
}

sg_status sg_node_set_lod(sg_scene *s, sg_node n, sg_lod_mode mode, const float *t, int count)
{
	int i;
	if ((mode != SG_LOD_DISTANCE && mode != SG_LOD_PIXELS) || !t || count < 1 || count > SG_LOD_MAX)
		return sg_err(SG_EINVAL, "sg_node_set_lod: bad mode, thresholds or count");
	for (i = 0; i < count; i++) {
		if (!isfinite(t[i]) || t[i] <= 0 ||
		    (i && (mode == SG_LOD_DISTANCE ? t[i] <= t[i - 1] : t[i] >= t[i - 1])))
			return sg_err(SG_EINVAL, "sg_node_set_lod: thresholds must be > 0 and strictly %s",
			              mode == SG_LOD_DISTANCE ? "increasing" : "decreasing");
	}
	EXT_SETTER(s, n, "sg_node_set_lod", 0, {
		e->kind = SG_NODE_LOD;
		e->lod_mode = (uint8_t)mode;
		e->lod_count = (uint8_t)count;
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
