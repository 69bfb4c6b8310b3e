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
static sg_status txn_open(sg_scene *s, int implicit, int replay, struct sgi_txn **out)
{
	struct sgi_thread *t = sgi_self();
	struct sgi_txn *tx = sgi_calloc(1, sizeof *tx);
	sg_status st;
	if (!tx)
		return sgi_err(SG_ENOMEM, "no memory for the transaction");
	tx->s = s;
	tx->implicit = implicit;
	tx->replay = replay;
	if (s->repl && !replay && (st = s->repl->acquire(s->repl_arg)) != SG_OK) {
		sgi_free(tx);
		return st;
	}
	sgi_sync_write_lock(s->sync);
	t->txn = tx;
	*out = tx;
	return SG_OK;
}

void sgi_w_close(struct sgi_txn *tx)
{
	sg_scene *s = tx->s;
	sgi_self()->txn = NULL;
	if (s->repl && !tx->replay)
		s->repl->release(s->repl_arg, &tx->cs);
	sgi_cs_free(&tx->cs);
	sgi_stats_publish(s); /* committed or aborted: the counters as they now are */
	sgi_sync_write_unlock(s->sync);
	sgi_free(tx->t);
	sgi_free(tx);
}

static void txn_abort(struct sgi_txn *tx)
{
	size_t i;
	if (tx->s->repl && !tx->replay)
		sgi_cs_encode_abort(tx, &tx->cs);
	for (i = 0; i < tx->n; i++) {
		struct sgi_pool *p = &tx->s->pools[tx->t[i].kind];
		struct sgi_slot *sl = sgi_pool_slot(p, tx->t[i].idx);
		sgi_ver_free(sl->pending);
		sl->pending = NULL;
		if (sl->created)
			sgi_pool_unalloc(p, tx->t[i].idx);
		else
			sl->live = sl->was_live;
		sl->touched = sl->created = 0;
		sl->flags = 0;
	}
	tx->n = 0;
}

static sg_status commit(struct sgi_txn *tx);

sg_status sgi_w_enter(sg_scene *s, const char *fn, struct sgi_txn **out)
{
	struct sgi_thread *t = sgi_self();
	if (!s)
		return sgi_err(SG_EINVAL, "%s: scene is NULL", fn);
	if (t->txn) {
		if (t->txn->s != s)
			return sgi_err(SG_ESTATE, "%s: a transaction is open on another scene", fn);
		*out = t->txn;
		return SG_OK;
	}
	if (t->rdepth)
		return sgi_err(SG_ESTATE, "%s: writer call inside a reader section", fn);
	return txn_open(s, 1, 0, out);
}

sg_status sgi_w_leave(struct sgi_txn *tx, sg_status st)
{
	if (!tx->implicit)
		return st;
	if (st == SG_OK)
		st = commit(tx);
	else
		txn_abort(tx);
	sgi_w_close(tx);
	return st;
}

sg_status sg_txn_begin(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	struct sgi_txn *tx;
	if (!s)
		return sgi_err(SG_EINVAL, "sg_txn_begin: scene is NULL");
	if (t->txn)
		return sgi_err(SG_ESTATE, "sg_txn_begin: transactions do not nest");
	if (t->rdepth)
		return sgi_err(SG_ESTATE, "sg_txn_begin: inside a reader section");
	return txn_open(s, 0, 0, &tx);
}

/* The caller's explicit transaction on s, or NULL with *st set (a result,
 * not an out-parameter: gcc -O3 cannot see that sgi_err() never answers
 * SG_OK, and would take the out-parameter for unset). */
static struct sgi_txn *own_txn(sg_scene *s, const char *fn, sg_status *st)
{
	struct sgi_thread *t = sgi_self();
	*st = SG_OK;
	if (!s)
		*st = sgi_err(SG_EINVAL, "%s: scene is NULL", fn);
	else if (!t->txn || t->txn->s != s || t->txn->implicit)
		*st = sgi_err(SG_ESTATE, "%s: no transaction open on this scene", fn);
	return *st ? NULL : t->txn;
}

sg_status sg_txn_commit(sg_scene *s)
{
	sg_status st;
	struct sgi_txn *tx = own_txn(s, "sg_txn_commit", &st);
	if (!tx)
		return st;
	st = commit(tx);
	sgi_w_close(tx);
	return st;
}

sg_status sg_txn_abort(sg_scene *s)
{
	sg_status st;
	struct sgi_txn *tx = own_txn(s, "sg_txn_abort", &st);
	if (!tx)
		return st;
	txn_abort(tx);
	sgi_w_close(tx);
	return SG_OK;
}

int sg_txn_active(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	return s && t->txn && t->txn->s == s && !t->txn->implicit;
}

/* --------------------------------------------------------- writer access */
static struct sgi_slot *slot(struct sgi_txn *tx, int kind, uint32_t idx)
{
	return sgi_pool_slot(&tx->s->pools[kind], idx);
}

/* Relaxed loads of heads below: only writers store heads, and we hold the
 * write lock. */
static struct sgi_ver *head(struct sgi_txn *tx, int kind, uint32_t idx)
{
	return atomic_load_explicit(sgi_pool_head(&tx->s->pools[kind], idx), memory_order_relaxed);
}
static struct sgi_ver *head_of(struct sgi_txn *tx, int kind, uint32_t idx) { return head(tx, kind, idx); }

const struct sgi_ver *sgi_w_peek(struct sgi_txn *tx, int kind, uint32_t idx)
{
	struct sgi_slot *sl = slot(tx, kind, idx);
	return sl->pending ? sl->pending : head(tx, kind, idx);
}

static int touch(struct sgi_txn *tx, int kind, uint32_t idx)
{
	struct sgi_slot *sl = slot(tx, kind, idx);
	if (sl->touched)
		return 0;
	if (tx->n == tx->cap) {
		size_t nc = tx->cap ? tx->cap * 2 : 16;
		struct sgi_touch *nt = sgi_realloc(tx->t, nc * sizeof *nt);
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

struct sgi_ver *sgi_w_edit(struct sgi_txn *tx, int kind, uint32_t idx)
{
	struct sgi_slot *sl = slot(tx, kind, idx);
	struct sgi_ver *v;
	if (sl->pending)
		return sl->pending;
	if (touch(tx, kind, idx) != 0)
		return NULL;
	v = sgi_ver_clone(head(tx, kind, idx));
	if (!v)
		return NULL; /* stays in the touch list with no pending: harmless */
	sl->pending = v;
	return v;
}

void sgi_w_flag(struct sgi_txn *tx, int kind, uint32_t idx, uint32_t flags)
{
	slot(tx, kind, idx)->flags |= flags;
}

sg_status sgi_w_create(struct sgi_txn *tx, int kind, uint32_t *out, struct sgi_ver **vout)
{
	struct sgi_pool *p = &tx->s->pools[kind];
	struct sgi_ver *v = sgi_ver_new(kind);
	uint32_t idx;
	sg_status st;
	struct sgi_slot *sl;
	if (!v)
		return SG_ENOMEM;
	if ((st = sgi_pool_alloc(p, &idx)) != SG_OK) {
		sgi_ver_free(v);
		return st;
	}
	sl = sgi_pool_slot(p, idx);
	if (touch(tx, kind, idx) != 0) {
		sgi_pool_unalloc(p, idx);
		sgi_ver_free(v);
		return SG_ENOMEM;
	}
	sl->created = 1;
	sl->was_live = 0;
	sl->pending = v;
	sl->flags = SGI_CH_DATA | SGI_CH_TEXID;
	*out = idx;
	*vout = v;
	return SG_OK;
}

sg_status sgi_w_kill(struct sgi_txn *tx, int kind, uint32_t idx)
{
	struct sgi_slot *sl = slot(tx, kind, idx);
	struct sgi_ver *v = sgi_ver_new(kind);
	if (!v || touch(tx, kind, idx) != 0) {
		sgi_ver_free(v);
		return SG_ENOMEM;
	}
	sgi_ver_free(sl->pending);
	v->dead = 1;
	sl->pending = v;
	sl->live = 0;
	return SG_OK;
}

/* ------------------------------------------------------------- replay */
sg_status sgi_w_replay_open(sg_scene *s, struct sgi_txn **out)
{
	struct sgi_thread *t = sgi_self();
	if (t->txn || t->rdepth)
		return sgi_err(SG_ESTATE, "sgi_repl_apply: inside a transaction or reader section");
	return txn_open(s, 0, 1, out);
}

sg_status sgi_w_install(struct sgi_txn *tx, int kind, uint32_t idx, int created, uint32_t gen, uint32_t flags,
                       struct sgi_ver *v)
{
	struct sgi_pool *p = &tx->s->pools[kind];
	struct sgi_slot *sl;
	sg_status st;
	if (created) {
		if ((st = sgi_pool_alloc_at(p, idx, gen)) != SG_OK) {
			sgi_ver_free(v);
			return sgi_err(st, "sgi_repl_apply: slot %u is not free on this replica", idx);
		}
	}
	sl = sgi_pool_slot(p, idx);
	if (!v && (v = sgi_ver_new(kind)) != NULL)
		v->dead = 1; /* a tombstone, as sgi_w_kill makes */
	if (!v || touch(tx, kind, idx) != 0) {
		if (created)
			sgi_pool_unalloc(p, idx);
		sgi_ver_free(v);
		return sgi_err(SG_ENOMEM, "sgi_repl_apply: no memory");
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

sg_status sgi_w_replay_end(struct sgi_txn *tx, int do_commit)
{
	sg_status st = SG_OK;
	if (do_commit)
		st = commit(tx);
	else
		txn_abort(tx);
	sgi_w_close(tx);
	return st;
}

/* -------------------------------------------------------------- commit */
/* A child's bounds in its parent's frame: what a children list sums. */
static void child_box(void *arg, uint32_t idx, struct sgi_box *acc)
{
	const struct sgi_node_ver *ch = SGI_CNODE(sgi_w_peek(arg, SGI_K_NODE, idx));
	float tmp[16];
	struct sgi_box b;
	if (ch) {
		sgi_node_box(ch, &b);
		sgi_box_add_transformed(acc, &b, sgi_node_local(ch, tmp));
	}
}

/* The children list keeps partial boxes (ids.c): only the paths this
 * transaction copied are summed again, so a group of 100k children costs
 * its changed children, not all of them.  The stale nodes are the
 * transaction's own (write-once before publication). */
static void node_box(struct sgi_txn *tx, const struct sgi_node_ver *n, struct sgi_box *out)
{
	sgi_box_empty(out);
	SGI_IDS_EACH(n->prims, x, sgi_box_add_box(out, &SGI_CPRIM(sgi_w_peek(tx, SGI_K_PRIM, x))->box));
	if (n->children) {
		const struct sgi_box *cb;
		sgi_ids_fix(n->children, child_box, tx);
		if ((cb = sgi_ids_box(n->children)))
			sgi_box_add_box(out, cb);
	}
}

/* 0 is no mark (propagate_bounds clears marks to it), so when the count
 * wraps every mark is cleared before it starts again at 1: a slot's old
 * mark must never pass for the new walk's.  Once per 2^32 walks. */
uint32_t sgi_w_stamp(sg_scene *s)
{
	if (++s->stamp == 0) {
		struct sgi_pool *p = &s->pools[SGI_K_NODE];
		uint32_t i, n = atomic_load_explicit(&p->nslots, memory_order_relaxed);
		for (i = 0; i < n; i++)
			sgi_pool_slot(p, i)->stamp = 0;
		s->stamp = 1;
	}
	return s->stamp;
}

struct worklist { uint32_t *v; size_t n, cap; };

static int wl_push(struct worklist *w, struct sgi_txn *tx, uint32_t idx)
{
	struct sgi_slot *sl = slot(tx, SGI_K_NODE, idx);
	if (sl->stamp == tx->s->stamp)
		return 0;
	if (w->n == w->cap) {
		size_t nc = w->cap ? w->cap * 2 : 32;
		uint32_t *nv = sgi_realloc(w->v, nc * sizeof *nv);
		if (!nv)
			return -1;
		w->v = nv;
		w->cap = nc;
	}
	w->v[w->n++] = idx;
	sl->stamp = tx->s->stamp;
	return 0;
}

static int wl_push_ids(struct worklist *w, struct sgi_txn *tx, const struct sgi_ids *ids)
{
	SGI_IDS_EACH(ids, x, {
		if (wl_push(w, tx, x) != 0)
			return -1;
	});
	return 0;
}

/* Node idx's bounds or transform changed: each parent's children list
 * sums its entry again (the path to the edge's key is copied stale), and
 * the parent goes on the worklist. */
static int wl_push_parents(struct worklist *w, struct sgi_txn *tx, const struct sgi_ids *parents)
{
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	uint32_t i;
	sgi_ids_it_init(&it, parents);
	while ((l = sgi_ids_it_next(&it)))
		for (i = 0; i < l->n; i++) {
			struct sgi_node_ver *pe = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, sgi_ids_leaf(l)[i]));
			/* 1: not a child there, nothing of it to sum. */
			if (!pe || sgi_ids_mark(&pe->children, sgi_ids_leaf_keys(l)[i]) < 0)
				return -1;
			if (wl_push(w, tx, sgi_ids_leaf(l)[i]) != 0)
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
static sg_status propagate_bounds(struct sgi_txn *tx)
{
	struct worklist w = {0};
	size_t i, head = 0;
	sg_status st = SG_OK;
	sgi_w_stamp(tx->s);
	for (i = 0; i < tx->n; i++) {
		struct sgi_slot *sl = slot(tx, tx->t[i].kind, tx->t[i].idx);
		const struct sgi_ver *v = sl->pending;
		if (!v)
			continue;
		if (tx->t[i].kind == SGI_K_NODE) {
			const struct sgi_node_ver *n = SGI_CNODE(v);
			const struct sgi_ver *h = sl->created ? NULL : head_of(tx, SGI_K_NODE, tx->t[i].idx);
			if (v->dead)
				continue;
			/* A new children list has stale paths to sum, whatever
			 * set it (a call, a replica's change set). */
			if (((sl->flags & SGI_CH_BOUNDS) || (h ? SGI_CNODE(h)->children : NULL) != n->children) &&
			    wl_push(&w, tx, tx->t[i].idx))
				goto nomem;
			if ((sl->flags & SGI_CH_XFORM) && wl_push_parents(&w, tx, n->parents))
				goto nomem;
		} else if (tx->t[i].kind == SGI_K_PRIM && (sl->flags & SGI_CH_BOUNDS) && !v->dead) {
			if (wl_push_ids(&w, tx, SGI_CPRIM(v)->owners))
				goto nomem;
		}
	}
	while (head < w.n) {
		uint32_t idx = w.v[head++];
		const struct sgi_node_ver *n = SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, idx));
		struct sgi_box b;
		struct sgi_node_ver *e;
		slot(tx, SGI_K_NODE, idx)->stamp = 0;
		if (!n || n->v.dead)
			continue;
		node_box(tx, n, &b);
		if (!b.empty == !n->empty && (b.empty || (!memcmp(b.min, n->bmin, sizeof b.min) &&
		                                          !memcmp(b.max, n->bmax, sizeof b.max))))
			continue;
		if (!(e = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, idx))))
			goto nomem;
		sgi_node_box_set(e, &b);
		if (wl_push_parents(&w, tx, e->parents))
			goto nomem;
	}
	goto out;
nomem:
	st = sgi_err(SG_ENOMEM, "sg_txn_commit: no memory to update bounds; transaction aborted");
out:
	for (i = head; i < w.n; i++)
		slot(tx, SGI_K_NODE, w.v[i])->stamp = 0;
	sgi_free(w.v);
	return st;
}

/* Every retire record that publishing will take, allocated now so that
 * publishing cannot fail; -1 when out of memory (*spare holds what was
 * allocated). */
static int reserve_retired(struct sgi_txn *tx, struct sgi_retired **spare)
{
	uint64_t need = 0;
	size_t i;
	for (i = 0; i < tx->n; i++) {
		struct sgi_slot *sl = slot(tx, tx->t[i].kind, tx->t[i].idx);
		if (!sl->pending || (sl->created && sl->pending->dead))
			continue;
		need += head(tx, tx->t[i].kind, tx->t[i].idx) != NULL;
		need += sl->pending->dead;
	}
	for (; need; need--) {
		struct sgi_retired *e = sgi_malloc(sizeof *e);
		if (!e)
			return -1;
		e->next = *spare;
		*spare = e;
	}
	return 0;
}

/* Moves a reserved record onto the front of *list, for v at seq. */
static struct sgi_retired *retire(struct sgi_retired **spare, struct sgi_retired **list, int op, uint64_t seq,
                                 struct sgi_ver *v)
{
	struct sgi_retired *e = *spare;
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
static uint64_t publish(struct sgi_txn *tx, size_t i, uint64_t seq, struct sgi_retired **spare,
                        struct sgi_retired **list)
{
	int kind = tx->t[i].kind;
	uint32_t idx = tx->t[i].idx;
	struct sgi_pool *p = &tx->s->pools[kind];
	struct sgi_slot *sl = sgi_pool_slot(p, idx);
	struct sgi_ver *v = sl->pending, *old;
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
		sgi_ver_free(v);
		sgi_pool_unalloc(p, idx);
		return 0;
	}
	sl->created = 0;
	old = head(tx, kind, idx);
	v->seq = seq;
	v->gen = gen;
	v->older = old;
	if (!v->dead) {
		if (kind == SGI_K_NODE)
			sgi_node_seal(SGI_NODE(v));
		sgi_cache_key_assign(kind, v, flags);
	}
	/* Release: a reader that loads this head sees the version's
	 * contents and its older link (sync.h). */
	atomic_store_explicit(sgi_pool_head(p, idx), v, memory_order_release);
	atomic_fetch_add_explicit(&tx->s->versions_live, 1, memory_order_relaxed);
	if (old) {
		retire(spare, list, SGI_RT_VER, seq, old);
		nret++;
	}
	if (v->dead) {
		struct sgi_retired *e = retire(spare, list, SGI_RT_UNLINK, seq, v);
		e->kind = (uint8_t)kind;
		e->idx = idx;
		e->gen = gen;
		nret++;
		sl->freed = seq;
		sgi_pool_release(p, idx);
	}
	return nret;
}

static sg_status commit(struct sgi_txn *tx)
{
	sg_scene *s = tx->s;
	struct sgi_retired *list = NULL, *spare = NULL, *e;
	uint64_t seq, nret = 0;
	size_t i;
	sg_status st;

	if (tx->n == 0)
		return SG_OK;
	/* Before anything is derived: replicas derive it themselves (repl.h). */
	if (s->repl && !tx->replay && sgi_cs_encode_commit(tx, &tx->cs) != 0) {
		st = sgi_err(SG_ENOMEM, "sg_txn_commit: no memory for the change set; transaction aborted");
		goto abort;
	}
	if ((st = propagate_bounds(tx)) != SG_OK)
		goto abort;
	if (reserve_retired(tx, &spare) != 0) {
		st = sgi_err(SG_ENOMEM, "sg_txn_commit: no memory; transaction aborted");
		goto abort;
	}
	seq = atomic_load_explicit(&s->seq, memory_order_relaxed) + 1;
	for (i = 0; i < tx->n; i++)
		nret += publish(tx, i, seq, &spare, &list);
	/* Release: a reader that takes this snapshot sees every head above. */
	atomic_store_explicit(&s->seq, seq, memory_order_release);
	s->commits++;
	tx->n = 0;
	sgi_reclaim_hand(s, list, nret);
	return SG_OK;
abort:
	while ((e = spare)) {
		spare = e->next;
		sgi_free(e);
	}
	txn_abort(tx);
	return st;
}
