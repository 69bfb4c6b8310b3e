/*
 * txn.c — transactions: how writers build, publish and abort.  See sync.h
 * shape of a writer call.
 */
#include <math.h>
#include <stdlib.h>

#include "cache_key.h"
#include "seal.h"
#include "write.h"

/* ------------------------------------------------------------- begin/end */
/* A replicated scene's writer first waits for the cluster-wide turn
 * (repl.h), before the write lock: a replica applying change sets takes
 * the write lock while this thread waits. */
static sg_status txn_open(sg_scene *s, int implicit, int replay, struct sg_txn **out)
{
	struct sg_thread *t = sg_self();
	struct sg_txn *tx = sg_calloc(1, sizeof *tx);
	sg_status st;
	if (!tx)
		return sg_err(SG_ENOMEM, "no memory for the transaction");
	tx->s = s;
	tx->implicit = implicit;
	tx->replay = replay;
	if (s->repl && !replay && (st = s->repl->acquire(s->repl_arg)) != SG_OK) {
		sg_free(tx);
		return st;
	}
	sg_sync_write_lock(s->sync);
	t->txn = tx;
	*out = tx;
	return SG_OK;
}

void sg_w_close(struct sg_txn *tx)
{
	sg_scene *s = tx->s;
	sg_self()->txn = NULL;
	if (s->repl && !tx->replay)
		s->repl->release(s->repl_arg, &tx->cs);
	sg_cs_free(&tx->cs);
	sg_stats_publish(s); /* committed or aborted: the counters as they now are */
	sg_sync_write_unlock(s->sync);
	sg_free(tx->t);
	sg_free(tx);
}

static void txn_abort(struct sg_txn *tx)
{
	size_t i;
	if (tx->s->repl && !tx->replay)
		sg_cs_encode_abort(tx, &tx->cs);
	for (i = 0; i < tx->n; i++) {
		struct sg_pool *p = &tx->s->pools[tx->t[i].kind];
		struct sg_slot *sl = sg_pool_slot(p, tx->t[i].idx);
		sg_ver_free(sl->pending);
		sl->pending = NULL;
		if (sl->created)
			sg_pool_unalloc(p, tx->t[i].idx);
		else
			sl->live = sl->was_live;
		sl->touched = sl->created = 0;
		sl->flags = 0;
	}
	tx->n = 0;
}

static sg_status commit(struct sg_txn *tx);

sg_status sg_w_enter(sg_scene *s, const char *fn, struct sg_txn **out)
{
	struct sg_thread *t = sg_self();
	if (!s)
		return sg_err(SG_EINVAL, "%s: scene is NULL", fn);
	if (t->txn) {
		if (t->txn->s != s)
			return sg_err(SG_ESTATE, "%s: a transaction is open on another scene", fn);
		*out = t->txn;
		return SG_OK;
	}
	if (t->rdepth)
		return sg_err(SG_ESTATE, "%s: writer call inside a reader section", fn);
	return txn_open(s, 1, 0, out);
}

sg_status sg_w_leave(struct sg_txn *tx, sg_status st)
{
	if (!tx->implicit)
		return st;
	if (st == SG_OK)
		st = commit(tx);
	else
		txn_abort(tx);
	sg_w_close(tx);
	return st;
}

sg_status sg_txn_begin(sg_scene *s)
{
	struct sg_thread *t = sg_self();
	struct sg_txn *tx;
	if (!s)
		return sg_err(SG_EINVAL, "sg_txn_begin: scene is NULL");
	if (t->txn)
		return sg_err(SG_ESTATE, "sg_txn_begin: transactions do not nest");
	if (t->rdepth)
		return sg_err(SG_ESTATE, "sg_txn_begin: inside a reader section");
	return txn_open(s, 0, 0, &tx);
}

/* The caller's explicit transaction on s, or NULL with *st set (a result,
 * not an out-parameter: gcc -O3 cannot see that sg_err() never answers
 * SG_OK, and would take the out-parameter for unset). */
static struct sg_txn *own_txn(sg_scene *s, const char *fn, sg_status *st)
{
	struct sg_thread *t = sg_self();
	*st = SG_OK;
	if (!s)
		*st = sg_err(SG_EINVAL, "%s: scene is NULL", fn);
	else if (!t->txn || t->txn->s != s || t->txn->implicit)
		*st = sg_err(SG_ESTATE, "%s: no transaction open on this scene", fn);
	return *st ? NULL : t->txn;
}

sg_status sg_txn_commit(sg_scene *s)
{
	sg_status st;
	struct sg_txn *tx = own_txn(s, "sg_txn_commit", &st);
	if (!tx)
		return st;
	st = commit(tx);
	sg_w_close(tx);
	return st;
}

sg_status sg_txn_abort(sg_scene *s)
{
	sg_status st;
	struct sg_txn *tx = own_txn(s, "sg_txn_abort", &st);
	if (!tx)
		return st;
	txn_abort(tx);
	sg_w_close(tx);
	return SG_OK;
}

int sg_txn_active(sg_scene *s)
{
	struct sg_thread *t = sg_self();
	return s && t->txn && t->txn->s == s && !t->txn->implicit;
}

/* --------------------------------------------------------- writer access */
static struct sg_slot *slot(struct sg_txn *tx, int kind, uint32_t idx)
{
	return sg_pool_slot(&tx->s->pools[kind], idx);
}

/* Relaxed loads of heads below: only writers store heads, and we hold the
 * write lock. */
static struct sg_ver *head(struct sg_txn *tx, int kind, uint32_t idx)
{
	return atomic_load_explicit(sg_pool_head(&tx->s->pools[kind], idx), memory_order_relaxed);
}
static struct sg_ver *head_of(struct sg_txn *tx, int kind, uint32_t idx) { return head(tx, kind, idx); }

const struct sg_ver *sg_w_peek(struct sg_txn *tx, int kind, uint32_t idx)
{
	struct sg_slot *sl = slot(tx, kind, idx);
	return sl->pending ? sl->pending : head(tx, kind, idx);
}

static int touch(struct sg_txn *tx, int kind, uint32_t idx)
{
	struct sg_slot *sl = slot(tx, kind, idx);
	if (sl->touched)
		return 0;
	if (tx->n == tx->cap) {
		size_t nc = tx->cap ? tx->cap * 2 : 16;
		struct sg_touch *nt = sg_realloc(tx->t, nc * sizeof *nt);
		if (!nt)
			return -1;
		tx->t = nt;
		tx->cap = nc;
	}
	tx->t[tx->n].kind = (uint8_t)kind;
	tx->t[tx->n].idx = idx;
	tx->n++;
	sl->touched = 1;
	sl->was_live = sl->live;
	return 0;
}

struct sg_ver *sg_w_edit(struct sg_txn *tx, int kind, uint32_t idx)
{
	struct sg_slot *sl = slot(tx, kind, idx);
	struct sg_ver *v;
	if (sl->pending)
		return sl->pending;
	if (touch(tx, kind, idx) != 0)
		return NULL;
	v = sg_ver_clone(head(tx, kind, idx));
	if (!v)
		return NULL; /* stays in the touch list with no pending: harmless */
	sl->pending = v;
	return v;
}

void sg_w_flag(struct sg_txn *tx, int kind, uint32_t idx, uint32_t flags)
{
	slot(tx, kind, idx)->flags |= flags;
}

sg_status sg_w_create(struct sg_txn *tx, int kind, uint32_t *out, struct sg_ver **vout)
{
	struct sg_pool *p = &tx->s->pools[kind];
	struct sg_ver *v = sg_ver_new(kind);
	uint32_t idx;
	sg_status st;
	struct sg_slot *sl;
	if (!v)
		return SG_ENOMEM;
	if ((st = sg_pool_alloc(p, &idx)) != SG_OK) {
		sg_ver_free(v);
		return st;
	}
	sl = sg_pool_slot(p, idx);
	if (touch(tx, kind, idx) != 0) {
		sg_pool_unalloc(p, idx);
		sg_ver_free(v);
		return SG_ENOMEM;
	}
	sl->created = 1;
	sl->was_live = 0;
	sl->pending = v;
	sl->flags = SG_CH_DATA | SG_CH_TEXID;
	*out = idx;
	*vout = v;
	return SG_OK;
}

sg_status sg_w_kill(struct sg_txn *tx, int kind, uint32_t idx)
{
	struct sg_slot *sl = slot(tx, kind, idx);
	struct sg_ver *v = sg_ver_new(kind);
	if (!v || touch(tx, kind, idx) != 0) {
		sg_ver_free(v);
		return SG_ENOMEM;
	}
	sg_ver_free(sl->pending);
	v->dead = 1;
	sl->pending = v;
	sl->live = 0;
	return SG_OK;
}

/* ------------------------------------------------------------- replay */
sg_status sg_w_replay_open(sg_scene *s, struct sg_txn **out)
{
	struct sg_thread *t = sg_self();
	if (t->txn || t->rdepth)
		return sg_err(SG_ESTATE, "sg_repl_apply: inside a transaction or reader section");
	return txn_open(s, 0, 1, out);
}

sg_status sg_w_install(struct sg_txn *tx, int kind, uint32_t idx, int created, uint32_t gen, uint32_t flags,
                       struct sg_ver *v)
{
	struct sg_pool *p = &tx->s->pools[kind];
	struct sg_slot *sl;
	sg_status st;
	if (created) {
		if ((st = sg_pool_alloc_at(p, idx, gen)) != SG_OK) {
			sg_ver_free(v);
			return sg_err(st, "sg_repl_apply: slot %u is not free on this replica", idx);
		}
	}
	sl = sg_pool_slot(p, idx);
	if (!v && (v = sg_ver_new(kind)) != NULL)
		v->dead = 1; /* a tombstone, as sg_w_kill makes */
	if (!v || touch(tx, kind, idx) != 0) {
		if (created)
			sg_pool_unalloc(p, idx);
		sg_ver_free(v);
		return sg_err(SG_ENOMEM, "sg_repl_apply: no memory");
	}
	if (created) {
		sl->created = 1;
		sl->was_live = 0;
	}
	if (v->dead)
		sl->live = 0;
	sl->pending = v;
	sl->flags = flags;
	return SG_OK;
}

sg_status sg_w_replay_end(struct sg_txn *tx, int do_commit)
{
	sg_status st = SG_OK;
	if (do_commit)
		st = commit(tx);
	else
		txn_abort(tx);
	sg_w_close(tx);
	return st;
}

/* -------------------------------------------------------------- commit */
static void sphere_from_box(struct sg_node_ver *n)
{
	int i;
	float r2 = 0;
	if (n->box.empty) {
		n->center[0] = n->center[1] = n->center[2] = 0;
		n->radius = 0;
		return;
	}
	for (i = 0; i < 3; i++) {
		float h = 0.5f * (n->box.max[i] - n->box.min[i]);
		n->center[i] = 0.5f * (n->box.max[i] + n->box.min[i]);
		r2 += h * h;
	}
	n->radius = sqrtf(r2);
}

/* A child's bounds in its parent's frame: what a children list sums. */
static void child_box(void *arg, uint32_t idx, struct sg_box *acc)
{
	const struct sg_node_ver *ch = CNODE(sg_w_peek(arg, SG_K_NODE, idx));
	if (ch)
		sg_box_add_transformed(acc, &ch->box, ch->local);
}

/* The children list keeps partial boxes (ids.c): only the paths this
 * transaction copied are summed again, so a group of 100k children costs
 * its changed children, not all of them.  The stale nodes are the
 * transaction's own (write-once before publication). */
static void node_box(struct sg_txn *tx, const struct sg_node_ver *n, struct sg_box *out)
{
	sg_box_empty(out);
	SG_IDS_EACH(n->prims, x, sg_box_add_box(out, &CPRIM(sg_w_peek(tx, SG_K_PRIM, x))->box));
	if (n->children) {
		const struct sg_box *cb;
		sg_ids_fix(n->children, child_box, tx);
		if ((cb = sg_ids_box(n->children)))
			sg_box_add_box(out, cb);
	}
}

struct worklist { uint32_t *v; size_t n, cap; };

static int wl_push(struct worklist *w, struct sg_txn *tx, uint32_t idx)
{
	struct sg_slot *sl = slot(tx, SG_K_NODE, idx);
	if (sl->stamp == tx->s->stamp)
		return 0;
	if (w->n == w->cap) {
		size_t nc = w->cap ? w->cap * 2 : 32;
		uint32_t *nv = sg_realloc(w->v, nc * sizeof *nv);
		if (!nv)
			return -1;
		w->v = nv;
		w->cap = nc;
	}
	w->v[w->n++] = idx;
	sl->stamp = tx->s->stamp;
	return 0;
}

static int wl_push_ids(struct worklist *w, struct sg_txn *tx, const struct sg_ids *ids)
{
	SG_IDS_EACH(ids, x, {
		if (wl_push(w, tx, x) != 0)
			return -1;
	});
	return 0;
}

/* Node idx's bounds or transform changed: each parent's children list
 * sums its entry again (the path to the edge's key is copied stale), and
 * the parent goes on the worklist. */
static int wl_push_parents(struct worklist *w, struct sg_txn *tx, const struct sg_ids *parents)
{
	struct sg_ids_it it;
	const struct sg_ids *l;
	uint32_t i;
	sg_ids_it_init(&it, parents);
	while ((l = sg_ids_it_next(&it)))
		for (i = 0; i < l->n; i++) {
			struct sg_node_ver *pe = NODE(sg_w_edit(tx, SG_K_NODE, sg_ids_leaf(l)[i]));
			struct sg_ids *nt;
			if (!pe)
				return -1;
			switch (sg_ids_touch(pe->children, sg_ids_leaf_keys(l)[i], &nt)) {
			case 0:
				sg_ids_unref(pe->children);
				pe->children = nt;
				break;
			case 1: /* not a child there: nothing of it to sum */
				break;
			default:
				return -1;
			}
			if (wl_push(w, tx, sg_ids_leaf(l)[i]) != 0)
				return -1;
		}
	return 0;
}

/*
 * Keeps bounds current: every node whose prims, children or a child's
 * transform changed gets its box recomputed, and a change goes on upward.
 * A DAG may bring a node back after its stamp was cleared; acyclicity
 * makes that terminate.
 */
static sg_status propagate_bounds(struct sg_txn *tx)
{
	struct worklist w = {0};
	size_t i, head = 0;
	sg_status st = SG_OK;
	tx->s->stamp++;
	for (i = 0; i < tx->n; i++) {
		struct sg_slot *sl = slot(tx, tx->t[i].kind, tx->t[i].idx);
		const struct sg_ver *v = sl->pending;
		if (!v)
			continue;
		if (tx->t[i].kind == SG_K_NODE) {
			const struct sg_node_ver *n = CNODE(v);
			const struct sg_ver *h = sl->created ? NULL : head_of(tx, SG_K_NODE, tx->t[i].idx);
			if (v->dead)
				continue;
			/* A new children list has stale paths to sum, whatever
			 * set it (a call, a replica's change set). */
			if (((sl->flags & SG_CH_BOUNDS) || (h ? CNODE(h)->children : NULL) != n->children) &&
			    wl_push(&w, tx, tx->t[i].idx))
				goto nomem;
			if ((sl->flags & SG_CH_XFORM) && wl_push_parents(&w, tx, n->parents))
				goto nomem;
		} else if (tx->t[i].kind == SG_K_PRIM && (sl->flags & SG_CH_BOUNDS) && !v->dead) {
			if (wl_push_ids(&w, tx, CPRIM(v)->owners))
				goto nomem;
		}
	}
	while (head < w.n) {
		uint32_t idx = w.v[head++];
		const struct sg_node_ver *n = CNODE(sg_w_peek(tx, SG_K_NODE, idx));
		struct sg_box b;
		struct sg_node_ver *e;
		slot(tx, SG_K_NODE, idx)->stamp = 0;
		if (!n || n->v.dead)
			continue;
		node_box(tx, n, &b);
		if (b.empty == n->box.empty && (b.empty || !memcmp(b.min, n->box.min, sizeof b.min)) &&
		    (b.empty || !memcmp(b.max, n->box.max, sizeof b.max)))
			continue;
		if (!(e = NODE(sg_w_edit(tx, SG_K_NODE, idx))))
			goto nomem;
		e->box = b;
		sphere_from_box(e);
		if (wl_push_parents(&w, tx, e->parents))
			goto nomem;
	}
	goto out;
nomem:
	st = sg_err(SG_ENOMEM, "sg_txn_commit: no memory to update bounds; transaction aborted");
out:
	for (i = head; i < w.n; i++)
		slot(tx, SG_K_NODE, w.v[i])->stamp = 0;
	sg_free(w.v);
	return st;
}

/* Every retire record that publishing will take, allocated now so that
 * publishing cannot fail; -1 when out of memory (*spare holds what was
 * allocated). */
static int reserve_retired(struct sg_txn *tx, struct sg_retired **spare)
{
	uint64_t need = 0;
	size_t i;
	for (i = 0; i < tx->n; i++) {
		struct sg_slot *sl = slot(tx, tx->t[i].kind, tx->t[i].idx);
		if (!sl->pending || (sl->created && sl->pending->dead))
			continue;
		need += head(tx, tx->t[i].kind, tx->t[i].idx) != NULL;
		need += sl->pending->dead;
	}
	for (; need; need--) {
		struct sg_retired *e = sg_malloc(sizeof *e);
		if (!e)
			return -1;
		e->next = *spare;
		*spare = e;
	}
	return 0;
}

/* Moves a reserved record onto the front of *list, for v at seq. */
static struct sg_retired *retire(struct sg_retired **spare, struct sg_retired **list, int op, uint64_t seq,
                                 struct sg_ver *v)
{
	struct sg_retired *e = *spare;
	*spare = e->next;
	e->op = (uint8_t)op;
	e->seq = seq;
	e->ver = v;
	e->next = *list;
	*list = e;
	return e;
}

/* Publishes the transaction's entry i as commit seq: seals it, gives it its
 * keys, stores the head.  Answers how many records it retired. */
static uint64_t publish(struct sg_txn *tx, size_t i, uint64_t seq, struct sg_retired **spare,
                        struct sg_retired **list)
{
	int kind = tx->t[i].kind;
	uint32_t idx = tx->t[i].idx;
	struct sg_pool *p = &tx->s->pools[kind];
	struct sg_slot *sl = sg_pool_slot(p, idx);
	struct sg_ver *v = sl->pending, *old;
	uint32_t gen = atomic_load_explicit(&sl->gen, memory_order_relaxed);
	uint32_t flags = sl->flags;
	uint64_t nret = 0;
	sl->pending = NULL;
	sl->touched = 0;
	sl->flags = 0;
	if (!v)
		return 0;
	if (sl->created && v->dead) { /* born and died unseen */
		sl->created = 0;
		sg_ver_free(v);
		sg_pool_unalloc(p, idx);
		return 0;
	}
	sl->created = 0;
	old = head(tx, kind, idx);
	v->seq = seq;
	v->gen = gen;
	v->older = old;
	if (!v->dead) {
		if (kind == SG_K_NODE)
			sg_node_seal(NODE(v));
		sg_cache_key_assign(kind, v, flags);
	}
	/* Release: a reader that loads this head sees the version's
	 * contents and its older link (sync.h). */
	atomic_store_explicit(sg_pool_head(p, idx), v, memory_order_release);
	atomic_fetch_add_explicit(&tx->s->versions_live, 1, memory_order_relaxed);
	if (old) {
		retire(spare, list, SG_RT_VER, seq, old);
		nret++;
	}
	if (v->dead) {
		struct sg_retired *e = retire(spare, list, SG_RT_UNLINK, seq, v);
		e->kind = (uint8_t)kind;
		e->idx = idx;
		e->gen = gen;
		nret++;
		sl->freed = seq;
		sg_pool_release(p, idx);
	}
	return nret;
}

static sg_status commit(struct sg_txn *tx)
{
	sg_scene *s = tx->s;
	struct sg_retired *list = NULL, *spare = NULL, *e;
	uint64_t seq, nret = 0;
	size_t i;
	sg_status st;

	if (tx->n == 0)
		return SG_OK;
	/* Before anything is derived: replicas derive it themselves (repl.h). */
	if (s->repl && !tx->replay && sg_cs_encode_commit(tx, &tx->cs) != 0) {
		st = sg_err(SG_ENOMEM, "sg_txn_commit: no memory for the change set; transaction aborted");
		goto abort;
	}
	if ((st = propagate_bounds(tx)) != SG_OK)
		goto abort;
	if (reserve_retired(tx, &spare) != 0) {
		st = sg_err(SG_ENOMEM, "sg_txn_commit: no memory; transaction aborted");
		goto abort;
	}
	seq = atomic_load_explicit(&s->seq, memory_order_relaxed) + 1;
	for (i = 0; i < tx->n; i++)
		nret += publish(tx, i, seq, &spare, &list);
	/* Release: a reader that takes this snapshot sees every head above. */
	atomic_store_explicit(&s->seq, seq, memory_order_release);
	s->commits++;
	tx->n = 0;
	sg_reclaim_hand(s, list, nret);
	return SG_OK;
abort:
	while ((e = spare)) {
		spare = e->next;
		sg_free(e);
	}
	txn_abort(tx);
	return st;
}
