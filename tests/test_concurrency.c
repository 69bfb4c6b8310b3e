/*
 * test_concurrency.c — writers and readers at once, on either backend.
 *
 *   test_graph_under_writers: 4 writers create, edit, destroy and rewire
 *     while 2 readers traverse inside reader sections and check, per
 *     snapshot, that links agree, bounds are tight, nothing destroyed is
 *     reachable, and each primitive's key only grows from one section to
 *     the next.  Each writer owns some permanent nodes and records what it
 *     did to them; at the end the graph must be exactly that.
 *   test_lost_updates: 4 writers increment per-node counters, half in
 *     transactions (get, set, commit), half under node locks; the final
 *     values are exact.
 *   test_stale_lookups: readers look up handles that writers are
 *     destroying; the answer is the object's value or SG_ESTALE, never
 *     another object's, and never a read of freed memory (ASan, TSan).
 *
 * Each runs for a fixed time (sgt_seconds), not a fixed count, so that it
 * ends in time under TSan too.
 */
#include "sgt.h"

#define W 4   /* writers */
#define R 2   /* readers */
#define K 6   /* permanent nodes per writer */
#define T 6   /* temporary nodes per writer */
#define MAXC 64

/* ------------------------------------------------- a small id->key map */
struct kmap {
	uint64_t *k, *v;
	size_t cap, n;
};

static uint64_t *kmap_slot(struct kmap *m, uint64_t id)
{
	size_t i;
	if ((m->n + 1) * 2 > m->cap) {
		struct kmap g = {calloc(m->cap ? m->cap * 2 : 256, 8), calloc(m->cap ? m->cap * 2 : 256, 8),
		                 m->cap ? m->cap * 2 : 256, 0};
		size_t j;
		for (j = 0; j < m->cap; j++)
			if (m->k[j])
				*kmap_slot(&g, m->k[j]) = m->v[j];
		free(m->k);
		free(m->v);
		*m = g;
	}
	for (i = (size_t)(id * 0x9E3779B97F4A7C15ULL >> 20) & (m->cap - 1); m->k[i]; i = (i + 1) & (m->cap - 1))
		if (m->k[i] == id)
			return &m->v[i];
	m->k[i] = id;
	m->n++;
	return &m->v[i];
}

/* ---------------------------------------------------- the big one */
struct expect_node {
	char name[SG_NAME_MAX];
	float t[3], sc[3];
	uint64_t user;
	sg_node kids[MAXC];
	size_t nkids;
	sg_prim prims[MAXC];
	size_t nprims;
};

struct writer {
	int id;
	struct world *w;
	pthread_t th;
	uint64_t rng;
	struct expect_node e[K];
	sg_node temps[T];      /* 0: empty */
	sg_prim tprim[T];      /* the temp's own prim */
	sg_prim pprims[4];     /* prims this writer hangs on its permanent nodes */
	long ops, cycles, stales, exists, busy, commits;
};

struct world {
	sg_scene *s;
	sg_node perm[W][K];
	_Atomic uint64_t pub[W][T]; /* temps, published for readers and other writers */
	_Atomic uint64_t pub_prim[W][4];
	_Atomic int stop;
	double end;
	struct writer wr[W];
	long sections[R], visited[R], key_checks[R];
};

static int list_find(const uint64_t *l, size_t n, uint64_t id)
{
	size_t i;
	for (i = 0; i < n; i++)
		if (l[i] == id)
			return (int)i;
	return -1;
}

static void list_remove(uint64_t *l, size_t *n, uint64_t id)
{
	int i = list_find(l, *n, id);
	if (i >= 0)
		l[i] = l[--*n];
}

/* Own temp destroyed (or detached): forget it in the records. */
static void forget_child(struct writer *me, sg_node c)
{
	int k;
	for (k = 0; k < K; k++)
		list_remove((uint64_t *)me->e[k].kids, &me->e[k].nkids, c.id);
}

static void forget_prim(struct writer *me, sg_prim p)
{
	int k;
	for (k = 0; k < K; k++)
		list_remove((uint64_t *)me->e[k].prims, &me->e[k].nprims, p.id);
}

static void random_positions(uint64_t *rng, float *pos, int n)
{
	int i;
	for (i = 0; i < 3 * n; i++)
		pos[i] = sgt_rand_float(rng, -2, 2);
}

/* Counts an expected-by-race status, fails on anything else. */
#define RACY(me, st, ...)                                                             \
	do {                                                                          \
		int s_ = (st);                                                        \
		if (s_ == SG_ECYCLE)                                                  \
			(me)->cycles++;                                               \
		else if (s_ == SG_ESTALE)                                             \
			(me)->stales++;                                               \
		else if (s_ == SG_EEXIST)                                             \
			(me)->exists++;                                               \
		else                                                                  \
			TCHECK(s_ == SG_OK, "%s: %s", sgt_name(s_), sg_errmsg());     \
	} while (0)

static void writer_step(struct writer *me)
{
	struct world *w = me->w;
	sg_scene *s = w->s;
	uint64_t *rng = &me->rng;
	int k = (int)sgt_rand_below(rng, K);
	struct expect_node *e = &me->e[k];
	sg_node self = w->perm[me->id][k];
	int op = (int)sgt_rand_below(rng, 100);
	int st;
	me->ops++;
	if (op < 12) { /* transform */
		float t[3], sc[3];
		int i;
		for (i = 0; i < 3; i++) {
			t[i] = sgt_rand_float(rng, -5, 5);
			sc[i] = sgt_rand_float(rng, 0.5f, 1.5f);
		}
		TOK(sg_node_set_translate(s, self, t));
		TOK(sg_node_set_scale(s, self, sc));
		memcpy(e->t, t, sizeof t);
		memcpy(e->sc, sc, sizeof sc);
	} else if (op < 18) { /* name */
		snprintf(e->name, sizeof e->name, "w%d-k%d-%ld", me->id, k, me->ops);
		TOK(sg_node_set_name(s, self, e->name));
	} else if (op < 34) { /* add any permanent node as a child */
		sg_node c = w->perm[sgt_rand_below(rng, W)][sgt_rand_below(rng, K)];
		if (e->nkids < MAXC && list_find((uint64_t *)e->kids, e->nkids, c.id) < 0) {
			st = sg_node_add_child(s, self, c);
			RACY(me, st);
			TCHECK(st != SG_EEXIST && st != SG_ESTALE, "permanent child: %s", sgt_name(st));
			if (st == SG_OK)
				e->kids[e->nkids++] = c;
		}
	} else if (op < 46) { /* remove a recorded child */
		if (e->nkids) {
			sg_node c = e->kids[sgt_rand_below(rng, (uint32_t)e->nkids)];
			TOK(sg_node_remove_child(s, self, c));
			list_remove((uint64_t *)e->kids, &e->nkids, c.id);
		}
	} else if (op < 58) { /* a temporary node with a prim, under an own permanent node */
		int t = (int)sgt_rand_below(rng, T);
		if (!me->temps[t].id && e->nkids < MAXC) {
			sg_node n;
			sg_prim p;
			float pos[9];
			char name[SG_NAME_MAX];
			random_positions(rng, pos, 3);
			TOK(sg_node_create(s, &n));
			TOK(sg_prim_create(s, SG_TRIANGLES, &p));
			TOK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 3, SG_COPY, NULL, NULL));
			snprintf(name, sizeof name, "temp%d", t);
			/* Build detached, then merge (paper 4.4). */
			TOK(sg_node_set_name(s, n, name));
			TOK(sg_node_set_translate(s, n, pos));
			TOK(sg_node_add_prim(s, n, p));
			TOK(sg_node_merge(s, self, n));
			e->kids[e->nkids++] = n;
			me->temps[t] = n;
			me->tprim[t] = p;
			atomic_store(&w->pub[me->id][t], n.id);
		}
	} else if (op < 68) { /* destroy a temporary node and its prim */
		int t = (int)sgt_rand_below(rng, T);
		if (me->temps[t].id) {
			atomic_store(&w->pub[me->id][t], 0);
			if (sgt_rand_below(rng, 2)) {
				/* Both in one transaction. */
				TOK(sg_txn_begin(s));
				TOK(sg_node_destroy(s, me->temps[t]));
				TOK(sg_prim_destroy(s, me->tprim[t]));
				TOK(sg_txn_commit(s));
			} else {
				TOK(sg_prim_destroy(s, me->tprim[t]));
				TOK(sg_node_destroy(s, me->temps[t]));
			}
			forget_child(me, me->temps[t]);
			me->temps[t] = SG_NULL_NODE;
			me->tprim[t] = SG_NULL_PRIM;
		}
	} else if (op < 76) { /* another writer's temp under one of ours (racy) */
		int t = (int)sgt_rand_below(rng, T), o = (int)sgt_rand_below(rng, W);
		sg_node other = {atomic_load(&w->pub[o][sgt_rand_below(rng, T)])};
		if (me->temps[t].id && other.id) {
			st = sg_node_add_child(s, me->temps[t], other);
			RACY(me, st);
			if (st == SG_OK && sgt_rand_below(rng, 2)) {
				st = sg_node_remove_child(s, me->temps[t], other);
				TCHECK(st == SG_OK || st == SG_ESTALE || st == SG_ENOENT, "%s", sgt_name(st));
			}
		}
	} else if (op < 86) { /* prims on permanent nodes: data changes, attach, detach */
		int q = (int)sgt_rand_below(rng, 4);
		sg_prim p = me->pprims[q];
		float pos[6];
		random_positions(rng, pos, 2);
		if (!p.id) {
			TOK(sg_prim_create(s, SG_LINES, &p));
			me->pprims[q] = p;
			atomic_store(&w->pub_prim[me->id][q], p.id);
		}
		switch (sgt_rand_below(rng, 5)) {
		case 0:
			TOK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, SG_COPY, NULL, NULL));
			break;
		case 1: {
			uint32_t c = 0;
			TOK(sg_prim_get_count(s, p, SG_ATTR_POSITION, &c));
			if (c)
				TOK(sg_prim_edit_array(s, p, SG_ATTR_POSITION, 1, pos, 1));
			break;
		}
		case 2:
			if (list_find((uint64_t *)e->prims, e->nprims, p.id) < 0 && e->nprims < MAXC) {
				TOK(sg_node_add_prim(s, self, p));
				e->prims[e->nprims++] = p;
			}
			break;
		case 3:
			if (list_find((uint64_t *)e->prims, e->nprims, p.id) >= 0) {
				TOK(sg_node_remove_prim(s, self, p));
				list_remove((uint64_t *)e->prims, &e->nprims, p.id);
			}
			break;
		case 4:
			if (sgt_rand_below(rng, 4) == 0) {
				atomic_store(&w->pub_prim[me->id][q], 0);
				TOK(sg_prim_destroy(s, p));
				forget_prim(me, p);
				me->pprims[q] = SG_NULL_PRIM;
			}
			break;
		}
	} else if (op < 94) { /* a transaction of several edits */
		int k2 = (int)sgt_rand_below(rng, K);
		sg_node other = w->perm[me->id][k2];
		float t[3] = {sgt_rand_float(rng, -5, 5), sgt_rand_float(rng, -5, 5), sgt_rand_float(rng, -5, 5)};
		uint64_t u = sgt_rand(rng);
		TOK(sg_txn_begin(s));
		TOK(sg_node_set_translate(s, self, t));
		TOK(sg_node_set_translate(s, other, t));
		TOK(sg_node_set_user(s, self, u));
		{
			/* A cycle refused inside a transaction leaves it open. */
			sg_node c = w->perm[sgt_rand_below(rng, W)][sgt_rand_below(rng, K)];
			if (e->nkids < MAXC && list_find((uint64_t *)e->kids, e->nkids, c.id) < 0) {
				st = sg_node_add_child(s, self, c);
				RACY(me, st);
				if (st == SG_OK)
					e->kids[e->nkids++] = c;
			}
		}
		TOK(sg_txn_commit(s));
		memcpy(e->t, t, sizeof t);
		memcpy(me->e[k2].t, t, sizeof t);
		e->user = u;
		me->commits++;
	} else { /* user value */
		e->user = sgt_rand(rng);
		TOK(sg_node_set_user(s, self, e->user));
	}
}

static void *writer_main(void *arg)
{
	struct writer *me = arg;
	int t;
	while (sgt_now() < me->w->end)
		writer_step(me);
	/* Leave only the permanent nodes and their prims. */
	for (t = 0; t < T; t++)
		if (me->temps[t].id) {
			atomic_store(&me->w->pub[me->id][t], 0);
			TOK(sg_node_destroy(me->w->s, me->temps[t]));
			TOK(sg_prim_destroy(me->w->s, me->tprim[t]));
			forget_child(me, me->temps[t]);
			me->temps[t] = SG_NULL_NODE;
		}
	return NULL;
}

struct reader {
	struct world *w;
	int id;
	pthread_t th;
};

static void *reader_main(void *arg)
{
	struct reader *r = arg;
	struct world *w = r->w;
	sg_scene *s = w->s;
	struct kmap keys = {0};
	char why[256];
	while (!atomic_load(&w->stop)) {
		sg_node roots[W * K], temps[W * T];
		size_t nt = 0, vis = 0, a;
		int i, j;
		uint64_t snap;
		TOK(sg_read_begin(s));
		snap = sg_read_seq(s);
		for (i = 0; i < W; i++)
			for (j = 0; j < K; j++)
				roots[i * K + j] = w->perm[i][j];
		for (i = 0; i < W; i++)
			for (j = 0; j < T; j++) {
				sg_node n = {atomic_load(&w->pub[i][j])};
				if (n.id)
					temps[nt++] = n;
			}
		/* Permanent nodes are never stale; published temps may be. */
		if (!sgt_check_graph(s, roots, W * K, 0, why, sizeof why, &vis))
			TCHECK(0, "reader %d, snapshot %llu: %s", r->id, (unsigned long long)snap, why);
		if (!sgt_check_graph(s, temps, nt, 1, why, sizeof why, &a))
			TCHECK(0, "reader %d, snapshot %llu: %s", r->id, (unsigned long long)snap, why);
		w->visited[r->id] += (long)(vis + a);
		/* Keys only grow from one section to the next (equal: unchanged). */
		for (i = 0; i < W; i++)
			for (j = 0; j < 4; j++) {
				sg_prim p = {atomic_load(&w->pub_prim[i][j])};
				uint64_t k, *slot;
				sg_status st;
				if (!p.id)
					continue;
				st = sg_prim_get_key(s, p, &k);
				if (st == SG_ESTALE)
					continue;
				TCHECK(st == SG_OK, "get_key: %s", sgt_name(st));
				slot = kmap_slot(&keys, p.id);
				TCHECK(k >= *slot, "prim %#llx key went back from %llu to %llu", (unsigned long long)p.id,
				       (unsigned long long)*slot, (unsigned long long)k);
				*slot = k;
				w->key_checks[r->id]++;
			}
		TCHECK(sg_read_seq(s) == snap, "snapshot moved inside a section");
		TOK(sg_read_end(s));
		w->sections[r->id]++;
	}
	free(keys.k);
	free(keys.v);
	return NULL;
}

static void test_graph_under_writers(void **state)
{
	struct world *w = calloc(1, sizeof *w);
	struct reader rd[R];
	int i, k;
	long ops = 0, cycles = 0, stales = 0, exists = 0, commits = 0;
	sg_scene_stats st;
	char why[256];
	(void)state;
	atomic_store(&sgt_tfails, 0);
	w->s = sgt_scene_new();
	for (i = 0; i < W; i++)
		for (k = 0; k < K; k++) {
			OK(sg_node_create(w->s, &w->perm[i][k]));
			w->wr[i].e[k].sc[0] = w->wr[i].e[k].sc[1] = w->wr[i].e[k].sc[2] = 1;
		}
	w->end = sgt_now() + sgt_seconds(3.0);
	for (i = 0; i < R; i++) {
		rd[i].w = w;
		rd[i].id = i;
		assert_int_equal(pthread_create(&rd[i].th, NULL, reader_main, &rd[i]), 0);
	}
	for (i = 0; i < W; i++) {
		w->wr[i].id = i;
		w->wr[i].w = w;
		w->wr[i].rng = 0x9E3779B97F4A7C15ULL * (uint64_t)(i + 1);
		assert_int_equal(pthread_create(&w->wr[i].th, NULL, writer_main, &w->wr[i]), 0);
	}
	for (i = 0; i < W; i++)
		pthread_join(w->wr[i].th, NULL);
	atomic_store(&w->stop, 1);
	for (i = 0; i < R; i++)
		pthread_join(rd[i].th, NULL);
	assert_no_thread_failures();
	for (i = 0; i < W; i++) {
		ops += w->wr[i].ops;
		cycles += w->wr[i].cycles;
		stales += w->wr[i].stales;
		exists += w->wr[i].exists;
		commits += w->wr[i].commits;
	}
	print_message("%s: %ld writer ops (%ld transactions), ECYCLE %ld, ESTALE %ld, EEXIST %ld; "
	              "readers: %ld + %ld sections, %ld + %ld nodes checked, %ld key checks\n",
	              sg_backend_name(), ops, commits, cycles, stales, exists, w->sections[0], w->sections[1],
	              w->visited[0], w->visited[1], w->key_checks[0] + w->key_checks[1]);
	assert_true(ops > 100);
	assert_true(cycles > 0); /* permanent nodes rewired by 4 writers must collide */
	for (i = 0; i < R; i++)
		assert_true(w->sections[i] > 0);

	/* The final graph is exactly what the writers say they did. */
	for (i = 0; i < W; i++)
		for (k = 0; k < K; k++) {
			struct expect_node *e = &w->wr[i].e[k];
			sg_node n = w->perm[i][k], kids[MAXC];
			sg_prim prims[MAXC];
			char name[SG_NAME_MAX];
			float m[16];
			uint64_t u;
			size_t c, j;
			OK(sg_node_get_name(w->s, n, name, sizeof name));
			assert_string_equal(name, e->name);
			OK(sg_node_get_user(w->s, n, &u));
			assert_true(u == e->user);
			OK(sg_node_get_local_matrix(w->s, n, m));
			{
				/* T * S exactly: no rotation was ever set. */
				float x[16] = {e->sc[0], 0, 0, 0, 0, e->sc[1], 0, 0, 0, 0, e->sc[2], 0, e->t[0], e->t[1], e->t[2], 1};
				assert_memory_equal(m, x, sizeof m);
			}
			OK(sg_node_get_children(w->s, n, kids, MAXC, &c));
			assert_int_equal(c, e->nkids);
			for (j = 0; j < c; j++)
				assert_true(list_find((uint64_t *)e->kids, e->nkids, kids[j].id) >= 0);
			OK(sg_node_get_prims(w->s, n, prims, MAXC, &c));
			assert_int_equal(c, e->nprims);
			for (j = 0; j < c; j++)
				assert_true(list_find((uint64_t *)e->prims, e->nprims, prims[j].id) >= 0);
		}
	if (!sgt_check_graph(w->s, &w->perm[0][0], W * K, 0, why, sizeof why, NULL))
		fail_msg("final graph: %s", why);
	OK(sg_scene_stats_get(w->s, &st));
	assert_int_equal(st.nodes, W * K);
	{
		uint64_t np = 0;
		for (i = 0; i < W; i++)
			for (k = 0; k < 4; k++)
				np += w->wr[i].pprims[k].id != 0;
		assert_int_equal(st.prims, np);
		for (i = 0; i < W; i++)
			for (k = 0; k < 4; k++)
				if (w->wr[i].pprims[k].id)
					OK(sg_prim_destroy(w->s, w->wr[i].pprims[k]));
	}
	for (i = 0; i < W; i++)
		for (k = 0; k < K; k++)
			OK(sg_node_destroy(w->s, w->perm[i][k]));
	sgt_scene_empty_and_free(w->s);
	free(w);
}

/* ------------------------------------------------------ lost updates */
#define LN 8

struct counter_ctx {
	sg_scene *s;
	sg_node n[LN];
	double end;
	long max;
};

struct counter_writer {
	struct counter_ctx *c;
	int use_lock;
	uint64_t rng;
	long done[LN], busy;
	pthread_t th;
};

static void *counter_main(void *arg)
{
	struct counter_writer *me = arg;
	struct counter_ctx *c = me->c;
	long i;
	for (i = 0; i < c->max && (i % 64 || sgt_now() < c->end); i++) {
		int k = (int)sgt_rand_below(&me->rng, LN);
		uint64_t v = 0;
		if (me->use_lock) {
			/* The paper's way: hold the node while reading and writing it. */
			TOK(sg_node_lock(c->s, c->n[k]));
			TOK(sg_node_get_user(c->s, c->n[k], &v));
			TOK(sg_node_set_user(c->s, c->n[k], v + 1));
			TOK(sg_node_unlock(c->s, c->n[k]));
		} else {
			sg_status st;
			TOK(sg_txn_begin(c->s));
			TOK(sg_node_get_user(c->s, c->n[k], &v));
			st = sg_node_set_user(c->s, c->n[k], v + 1);
			if (st == SG_EBUSY) { /* locked by a lock writer: no waiting inside a txn */
				TOK(sg_txn_abort(c->s));
				me->busy++;
				i--;
				continue;
			}
			TOK(st);
			TOK(sg_txn_commit(c->s));
		}
		me->done[k]++;
	}
	return NULL;
}

static void test_lost_updates(void **state)
{
	struct counter_ctx c;
	struct counter_writer wr[4];
	int i, k;
	long total = 0, busy = 0;
	(void)state;
	atomic_store(&sgt_tfails, 0);
	memset(&c, 0, sizeof c);
	c.s = sgt_scene_new();
	c.max = 20000;
	for (k = 0; k < LN; k++)
		OK(sg_node_create(c.s, &c.n[k]));
	c.end = sgt_now() + sgt_seconds(1.5);
	memset(wr, 0, sizeof wr);
	for (i = 0; i < 4; i++) {
		wr[i].c = &c;
		wr[i].use_lock = i & 1;
		wr[i].rng = 12345u + (uint64_t)i * 977;
		assert_int_equal(pthread_create(&wr[i].th, NULL, counter_main, &wr[i]), 0);
	}
	for (i = 0; i < 4; i++)
		pthread_join(wr[i].th, NULL);
	assert_no_thread_failures();
	for (k = 0; k < LN; k++) {
		uint64_t v, want = 0;
		for (i = 0; i < 4; i++)
			want += (uint64_t)wr[i].done[k];
		OK(sg_node_get_user(c.s, c.n[k], &v));
		assert_int_equal(v, want);
		total += (long)want;
		OK(sg_node_destroy(c.s, c.n[k]));
	}
	for (i = 0; i < 4; i++)
		busy += wr[i].busy;
	print_message("%ld increments, exact; %ld transactions refused with SG_EBUSY and retried\n", total, busy);
	assert_true(total > 0);
	sgt_scene_empty_and_free(c.s);
}

/* ---------------------------------------------------- stale lookups */
#define RING 64

struct stale_ctx {
	sg_scene *s;
	_Atomic uint64_t ring[RING];
	_Atomic int stop;
	double end;
	long lookups[2], hits[2], stale[2];
};

struct stale_reader {
	struct stale_ctx *c;
	int id;
	pthread_t th;
};

#define BACKLOG 1500 /* live nodes per writer: 2 writers grow the pool past 2 storage blocks */

static void *stale_writer(void *arg)
{
	struct stale_ctx *c = arg;
	uint64_t i = 0;
	sg_node *backlog = calloc(BACKLOG, sizeof *backlog);
	size_t b;
	while (sgt_now() < c->end) {
		sg_node n, kid;
		/* Keep a backlog alive so that the pool grows (new slot blocks
		 * published) while readers index it. */
		sg_status full;
		b = (size_t)(i % BACKLOG);
		if (backlog[b].id)
			TOK(sg_node_destroy(c->s, backlog[b]));
		backlog[b].id = 0;
		/* The pool's cap is reached when the reclaimer falls behind (a
		 * loaded machine starves it): SG_EFULL is then the documented
		 * answer, and the writer backs off until slots come back. */
		full = sg_node_create(c->s, &backlog[b]);
		if (full == SG_EFULL) {
			struct timespec ts = {0, 1000000};
			nanosleep(&ts, NULL);
			continue;
		}
		TOK(full);
		/* The node's value names the node: a reader that gets a value
		 * through a handle must get this one.  Created and set in one
		 * transaction, so that every snapshot that has the node has the
		 * value (a reader section opened before the handle was published
		 * may legitimately show an older state of it, or none). */
		TOK(sg_txn_begin(c->s));
		if (sg_node_create(c->s, &n) != SG_OK || sg_node_create(c->s, &kid) != SG_OK) {
			TOK(sg_txn_abort(c->s)); /* full: see above */
			continue;
		}
		TOK(sg_node_set_user(c->s, n, n.id));
		TOK(sg_node_add_child(c->s, n, kid));
		TOK(sg_txn_commit(c->s));
		atomic_store(&c->ring[i++ % RING], n.id);
		TOK(sg_node_destroy(c->s, kid));
		TOK(sg_node_destroy(c->s, n));
	}
	for (b = 0; b < BACKLOG; b++)
		if (backlog[b].id)
			TOK(sg_node_destroy(c->s, backlog[b]));
	free(backlog);
	return NULL;
}

static void *stale_reader_main(void *arg)
{
	struct stale_reader *r = arg;
	struct stale_ctx *c = r->c;
	while (!atomic_load(&c->stop)) {
		int i, in_section = (int)(c->lookups[r->id] & 1);
		if (in_section)
			TOK(sg_read_begin(c->s));
		for (i = 0; i < RING; i++) {
			sg_node n = {atomic_load(&c->ring[i])};
			uint64_t v = 0;
			size_t cnt;
			sg_status st;
			if (!n.id)
				continue;
			st = sg_node_get_user(c->s, n, &v);
			c->lookups[r->id]++;
			if (st == SG_OK) {
				TCHECK(v == n.id, "handle %#llx answered another object's value %#llx",
				       (unsigned long long)n.id, (unsigned long long)v);
				c->hits[r->id]++;
			} else {
				TCHECK(st == SG_ESTALE, "%s", sgt_name(st));
				c->stale[r->id]++;
			}
			st = sg_node_get_children(c->s, n, NULL, 0, &cnt);
			TCHECK(st == SG_OK || st == SG_ESTALE, "%s", sgt_name(st));
		}
		if (in_section)
			TOK(sg_read_end(c->s));
	}
	return NULL;
}

static void test_stale_lookups(void **state)
{
	struct stale_ctx *c = calloc(1, sizeof *c);
	struct stale_reader rd[2];
	pthread_t wt[2];
	int i;
	(void)state;
	atomic_store(&sgt_tfails, 0);
	{
		/* A pool that starts small and grows by small blocks. */
		sg_scene_config cfg;
		sg_scene_config_default(&cfg);
		cfg.nodes = (sg_pool_config){.initial = 64, .block = 64, .max = 1u << 16, .grow = 1};
		OK(sg_scene_create(&cfg, &c->s));
	}
	c->end = sgt_now() + sgt_seconds(1.5);
	for (i = 0; i < 2; i++) {
		rd[i].c = c;
		rd[i].id = i;
		assert_int_equal(pthread_create(&rd[i].th, NULL, stale_reader_main, &rd[i]), 0);
		assert_int_equal(pthread_create(&wt[i], NULL, stale_writer, c), 0);
	}
	for (i = 0; i < 2; i++)
		pthread_join(wt[i], NULL);
	atomic_store(&c->stop, 1);
	for (i = 0; i < 2; i++)
		pthread_join(rd[i].th, NULL);
	assert_no_thread_failures();
	{
		sg_scene_stats st;
		OK(sg_scene_stats_get(c->s, &st));
		print_message("%ld lookups: %ld live, %ld stale; node pool grew to %llu slots\n",
		              c->lookups[0] + c->lookups[1], c->hits[0] + c->hits[1], c->stale[0] + c->stale[1],
		              (unsigned long long)st.node_slots);
	}
	sgt_scene_empty_and_free(c->s);
	free(c);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_graph_under_writers),
		cmocka_unit_test(test_lost_updates),
		cmocka_unit_test(test_stale_lookups),
	};
	return cmocka_run_group_tests_name("concurrency", tests, NULL, NULL);
}
