/*
 * test_fanout.c — lists of K = 100k (10k under TSan, whose build would
 * otherwise take minutes): a group of K children (fan-out) and a primitive
 * of K users (fan-in).  After adds, removes, moves, aborts and destruction:
 * children in call order, each child naming the group once as a parent,
 * primitives and owners matching, and bounds exact (the children lists sum
 * partial boxes, ids.c; these prove the sums equal a rescan).  A failed
 * edit under the fault injector changes nothing, and readers traversing
 * the group while writers edit it see one snapshot per reader section —
 * getters, and the view stage walking all K children in every frame.
 */
#include "sgt.h"
#include "fault.h"

#ifdef SGT_TSAN
#define K 10000
#else
#define K 100000
#endif
#define COLS 317

static sg_prim quad(sg_scene *s, float h)
{
	float pos[12] = {-h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0};
	sg_prim p;
	OK(sg_prim_create(s, SG_QUADS, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 4, SG_COPY, NULL, NULL));
	return p;
}

/* The model: the group's children in order and where each sits. */
struct fan { sg_node *kid; float (*at)[3]; size_t n, cap; };

static void fan_push(struct fan *f, sg_node n, const float t[3])
{
	if (f->n == f->cap) {
		f->cap = f->cap ? 2 * f->cap : 1024;
		f->kid = realloc(f->kid, f->cap * sizeof *f->kid);
		f->at = realloc(f->at, f->cap * sizeof *f->at);
		assert_non_null(f->kid);
		assert_non_null(f->at);
	}
	f->kid[f->n] = n;
	memcpy(f->at[f->n++], t, 3 * sizeof(float));
}

static void fan_drop(struct fan *f, size_t i)
{
	memmove(f->kid + i, f->kid + i + 1, (f->n - i - 1) * sizeof *f->kid);
	memmove(f->at + i, f->at + i + 1, (f->n - i - 1) * sizeof *f->at);
	f->n--;
}

static sg_node child_at(sg_scene *s, sg_prim q, const float t[3])
{
	sg_node n;
	OK(sg_node_create(s, &n));
	OK(sg_node_set_translate(s, n, t));
	OK(sg_node_add_prim(s, n, q));
	return n;
}

/* Every child of g in order, and g's bounds exactly the union of its
 * children's (quads of half size h, at f->at); with links, each child names
 * g once as its parent (100k getter calls: not after every step, to keep
 * the sanitizer builds' time down). */
static void check_fan_(sg_scene *s, sg_node g, const struct fan *f, float h, int links)
{
	sg_node *got = malloc((f->n + 1) * sizeof *got), par[4];
	size_t c, i, np;
	sg_bounds b;
	float mn[3] = {INFINITY, INFINITY, 0}, mx[3] = {-INFINITY, -INFINITY, 0};
	assert_non_null(got);
	OK(sg_node_get_children(s, g, got, f->n + 1, &c));
	assert_int_equal(c, f->n);
	for (i = 0; i < c; i++) {
		if (got[i].id != f->kid[i].id)
			fail_msg("child %zu of %zu is %#llx, the model says %#llx", i, c, (unsigned long long)got[i].id,
			         (unsigned long long)f->kid[i].id);
		if (links) {
			OK(sg_node_get_parents(s, got[i], par, 4, &np));
			if (np != 1 || par[0].id != g.id)
				fail_msg("child %zu: %zu parents", i, np);
		}
		for (int a = 0; a < 2; a++) {
			mn[a] = fminf(mn[a], f->at[i][a] - h);
			mx[a] = fmaxf(mx[a], f->at[i][a] + h);
		}
	}
	OK(sg_node_get_bounds(s, g, &b));
	assert_int_equal(b.empty, f->n == 0);
	if (f->n)
		for (i = 0; i < 3; i++)
			if (b.min[i] != mn[i] || b.max[i] != mx[i])
				fail_msg("bounds axis %zu [%g, %g], the children say [%g, %g]", i, b.min[i], b.max[i], mn[i],
				         mx[i]);
	free(got);
}

#define check_fan(s, g, f, h) check_fan_((s), (g), (f), (h), 0)
#define check_links(s, g, f, h) check_fan_((s), (g), (f), (h), 1)

static void build_fan(sg_scene *s, sg_node g, sg_prim q, struct fan *f, size_t n)
{
	size_t i;
	for (i = 0; i < n; i++) {
		float t[3] = {(float)(i % COLS), (float)(i / COLS), 0};
		if (i % 1024 == 0)
			OK(sg_txn_begin(s));
		sg_node c = child_at(s, q, t);
		OK(sg_node_add_child(s, g, c));
		fan_push(f, c, t);
		if (i % 1024 == 1023 || i == n - 1)
			OK(sg_txn_commit(s));
	}
}

static void fan_free(struct fan *f)
{
	free(f->kid);
	free(f->at);
	memset(f, 0, sizeof *f);
}

static void test_fan_out(void **state)
{
	sg_scene *s = *state;
	sg_node g, g2;
	sg_prim q = quad(s, 0.5f);
	struct fan f = {0}, f2 = {0}, saved = {0};
	sg_bounds before, after;
	size_t i;
	OK(sg_node_create(s, &g));
	OK(sg_node_create(s, &g2));
	build_fan(s, g, q, &f, K);
	check_fan(s, g, &f, 0.5f);

	/* Removes, one commit each: the corners that define the bounds first
	 * (each shrinks them), then every 97th. */
	{
		size_t corner[2] = {f.n - 1, 0};
		for (i = 0; i < 2; i++) {
			OK(sg_node_remove_child(s, g, f.kid[corner[i]]));
			fan_drop(&f, corner[i]);
			check_fan(s, g, &f, 0.5f);
		}
	}
	for (i = f.n; i-- > 0;)
		if (i % 97 == 0) {
			OK(sg_node_remove_child(s, g, f.kid[i]));
			fan_drop(&f, i);
		}
	check_fan(s, g, &f, 0.5f);
	EXPECT(SG_ENOENT, sg_node_remove_child(s, g, g2));

	/* Moves: 64 children to another group, in one transaction. */
	OK(sg_txn_begin(s));
	for (i = 0; i < 64; i++) {
		size_t at = (i * 7919) % f.n;
		OK(sg_node_remove_child(s, g, f.kid[at]));
		OK(sg_node_add_child(s, g2, f.kid[at]));
		fan_push(&f2, f.kid[at], f.at[at]);
		fan_drop(&f, at);
	}
	OK(sg_txn_commit(s));
	check_fan(s, g, &f, 0.5f);
	check_fan(s, g2, &f2, 0.5f);

	/* An aborted transaction of adds, removes and a move far out. */
	OK(sg_node_get_bounds(s, g, &before));
	saved.n = saved.cap = f.n;
	saved.kid = malloc(f.n * sizeof *saved.kid);
	saved.at = malloc(f.n * sizeof *saved.at);
	memcpy(saved.kid, f.kid, f.n * sizeof *f.kid);
	memcpy(saved.at, f.at, f.n * sizeof *f.at);
	OK(sg_txn_begin(s));
	for (i = 0; i < 10; i++) {
		float t[3] = {-50.0f - (float)i, 0, 0};
		OK(sg_node_add_child(s, g, child_at(s, q, t)));
		OK(sg_node_remove_child(s, g, f.kid[i * 100]));
	}
	{
		float far[3] = {1e4f, 1e4f, 0};
		OK(sg_node_set_translate(s, f.kid[5], far));
	}
	OK(sg_txn_abort(s));
	OK(sg_node_get_bounds(s, g, &after));
	assert_memory_equal(&before, &after, sizeof before);
	check_links(s, g, &saved, 0.5f);

	/* One child moved out grows the bounds, moved back shrinks them. */
	{
		float far[3] = {-1000, 2000, 0};
		OK(sg_node_set_translate(s, f.kid[f.n / 2], far));
		memcpy(f.at[f.n / 2], far, sizeof far);
		check_fan(s, g, &f, 0.5f);
		OK(sg_node_set_translate(s, f.kid[f.n / 2], saved.at[f.n / 2]));
		memcpy(f.at[f.n / 2], saved.at[f.n / 2], sizeof far);
		check_fan(s, g, &f, 0.5f);
	}
	/* A transaction editing one child's position inside the bounds. */
	OK(sg_txn_begin(s));
	{
		float t[3] = {1.25f, 2.5f, 0};
		OK(sg_node_set_translate(s, f.kid[f.n / 3], t));
		memcpy(f.at[f.n / 3], t, sizeof t);
	}
	OK(sg_txn_commit(s));
	check_fan(s, g, &f, 0.5f);

	/* Destroying children takes them out of the group. */
	for (i = 0; i < 5; i++) {
		OK(sg_node_destroy(s, f.kid[f.n - 1 - i * 1000]));
		fan_drop(&f, f.n - 1 - i * 1000);
	}
	check_links(s, g, &f, 0.5f);
	check_links(s, g2, &f2, 0.5f);
	fan_free(&f);
	fan_free(&f2);
	fan_free(&saved);
}

static void test_fan_in(void **state)
{
	sg_scene *s = *state;
	sg_prim p = quad(s, 0.5f), got[4];
	sg_node h;
	struct fan f = {0};
	size_t i, c;
	OK(sg_node_create(s, &h));
	build_fan(s, h, p, &f, K);
	check_links(s, h, &f, 0.5f);
	/* Every 101st user drops the primitive; its bounds go empty. */
	for (i = 0; i < f.n; i += 101) {
		sg_bounds b;
		OK(sg_node_remove_prim(s, f.kid[i], p));
		OK(sg_node_get_prims(s, f.kid[i], got, 4, &c));
		assert_int_equal(c, 0);
		OK(sg_node_get_bounds(s, f.kid[i], &b));
		assert_true(b.empty);
		EXPECT(SG_ENOENT, sg_node_remove_prim(s, f.kid[i], p));
	}
	for (i = f.n; i-- > 0;)
		if (i % 101 == 0) /* the model: those no longer count for h */
			OK(sg_node_remove_child(s, h, f.kid[i])), fan_drop(&f, i);
	check_fan(s, h, &f, 0.5f);
	for (i = 0; i < f.n; i++) {
		OK(sg_node_get_prims(s, f.kid[i], got, 4, &c));
		if (c != 1 || got[0].id != p.id)
			fail_msg("user %zu holds %zu primitives", i, c);
	}
	EXPECT(SG_EEXIST, sg_node_add_prim(s, f.kid[7], p));
	/* The primitive grows: every owner's bounds and h's follow. */
	{
		float pos[12] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
		OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 4, SG_COPY, NULL, NULL));
		check_fan(s, h, &f, 1.0f);
	}
	/* Destroyed, it leaves every owner. */
	OK(sg_prim_destroy(s, p));
	for (i = 0; i < f.n; i += 997) {
		OK(sg_node_get_prims(s, f.kid[i], got, 4, &c));
		assert_int_equal(c, 0);
	}
	{
		sg_bounds b;
		OK(sg_node_get_bounds(s, h, &b));
		assert_true(b.empty);
	}
	fan_free(&f);
}

/* The group's children and bounds, as a digest for "changed nothing". */
static uint64_t fan_digest(sg_scene *s, sg_node g, size_t cap)
{
	sg_node *got = malloc(cap * sizeof *got);
	size_t c, i;
	sg_bounds b;
	uint64_t h = 1469598103934665603ull;
	assert_non_null(got);
	OK(sg_node_get_children(s, g, got, cap, &c));
	OK(sg_node_get_bounds(s, g, &b));
	for (i = 0; i < c && i < cap; i++)
		h = (h ^ got[i].id) * 1099511628211ull;
	h = (h ^ c) * 1099511628211ull;
	for (i = 0; i < sizeof b; i++)
		h = (h ^ ((unsigned char *)&b)[i]) * 1099511628211ull;
	free(got);
	return h;
}

/* Runs `what` with the n-th allocation failing, n = 0, 1, ... until it
 * succeeds; every failure must be SG_ENOMEM and leave g as it was. */
#define UNDER_FAULTS(s, g, cap, what)                                                  \
	do {                                                                           \
		long n_;                                                               \
		uint64_t d0_ = fan_digest((s), (g), (cap)), d1_;                         \
		for (n_ = 0;; n_++) {                                                  \
			sg_status st_;                                                 \
			sgi_fault_fail_after(n_);                                       \
			st_ = (what);                                                  \
			sgi_fault_fail_after(-1);                                       \
			if (st_ == SG_OK)                                              \
				break;                                                 \
			if (sg_txn_active(s))                                          \
				OK(sg_txn_abort(s));                                   \
			assert_int_equal(st_, SG_ENOMEM);                              \
			d1_ = fan_digest((s), (g), (cap));                             \
			if (d0_ != d1_)                                                \
				fail_msg("%s failed at allocation %ld and changed the group", #what, n_); \
			assert_true(n_ < 1000);                                        \
		}                                                                      \
	} while (0)

static sg_status moved_in_txn(sg_scene *s, sg_node c, const float t[3])
{
	sg_status st = sg_txn_begin(s);
	if (!st)
		st = sg_node_set_translate(s, c, t);
	if (!st)
		st = sg_txn_commit(s);
	return st;
}

static void test_faults_on_huge_lists(void **state)
{
	sg_scene *s = *state;
	sg_node g, x;
	sg_prim q = quad(s, 0.5f);
	struct fan f = {0};
	float t[3] = {-3, -4, 0}, in[3] = {2.5f, 3.5f, 0};
	OK(sg_node_create(s, &g));
	build_fan(s, g, q, &f, K);
	x = child_at(s, q, t);
	UNDER_FAULTS(s, g, K + 2, sg_node_add_child(s, g, x));
	fan_push(&f, x, t);
	UNDER_FAULTS(s, g, K + 2, sg_node_remove_child(s, g, f.kid[K / 2]));
	fan_drop(&f, K / 2);
	UNDER_FAULTS(s, g, K + 2, sg_node_remove_child(s, g, f.kid[f.n - 1]));
	fan_drop(&f, f.n - 1);
	/* q has K + 1 users: one more and one less. */
	UNDER_FAULTS(s, g, K + 2, sg_node_add_prim(s, g, q));
	UNDER_FAULTS(s, g, K + 2, sg_node_remove_prim(s, g, q));
	UNDER_FAULTS(s, g, K + 2, moved_in_txn(s, f.kid[f.n / 3], in));
	memcpy(f.at[f.n / 3], in, sizeof in);
	check_links(s, g, &f, 0.5f);
	fan_free(&f);
}

/*
 * Appends in one transaction write in place into the right edge that the
 * first one copied (ids.c, "In place").  An abort leaves the group as the
 * last commit made it; an append that fails — at each of its allocations
 * in turn, a new leaf and a new inner node for full ones included, over
 * more than an inner node's 1,024 entries — leaves the transaction's own
 * list as it was (count and last child), and the commit of what succeeded
 * is exact.  The same for a primitive's users.
 */
#define APPENDS 1100

/* The group's child count and the parents of the child being added: a
 * failed append that wrote in place would show in the count. */
static void counts(sg_scene *s, sg_node g, sg_node x, size_t *nc, size_t *np)
{
	sg_node par[2];
	OK(sg_node_get_children(s, g, NULL, 0, nc));
	OK(sg_node_get_parents(s, x, par, 2, np));
}

static void test_appends_in_one_txn(void **state)
{
	sg_scene *s = *state;
	sg_node g, *kid = malloc(APPENDS * sizeof *kid);
	sg_prim q = quad(s, 0.5f), p;
	struct fan f = {0};
	size_t cap = K + APPENDS + 1, i;
	uint64_t d0;
	assert_non_null(kid);
	OK(sg_node_create(s, &g));
	build_fan(s, g, q, &f, K);
	d0 = fan_digest(s, g, cap);
	OK(sg_txn_begin(s));
	for (i = 0; i < 100; i++) {
		float t[3] = {-5, (float)i, 0};
		OK(sg_node_add_child(s, g, child_at(s, q, t)));
	}
	OK(sg_txn_abort(s));
	assert_true(fan_digest(s, g, cap) == d0);
	check_fan(s, g, &f, 0.5f);

	OK(sg_txn_begin(s));
	for (i = 0; i < APPENDS; i++) {
		float t[3] = {(float)(i % COLS), -3, 0};
		kid[i] = child_at(s, q, t);
		fan_push(&f, kid[i], t);
	}
	for (i = 0; i < APPENDS; i++) {
		size_t c0, c1, np;
		long n;
		counts(s, g, kid[i], &c0, &np);
		for (n = 0;; n++) {
			sg_status st;
			sgi_fault_fail_after(n);
			st = sg_node_add_child(s, g, kid[i]);
			sgi_fault_fail_after(-1);
			if (st == SG_OK)
				break;
			assert_int_equal(st, SG_ENOMEM);
			counts(s, g, kid[i], &c1, &np);
			if (c1 != c0 || np)
				fail_msg("append %zu failed at allocation %ld and changed the lists", i, n);
			assert_true(n < 100);
		}
	}
	OK(sg_txn_commit(s));
	check_links(s, g, &f, 0.5f);

	/* The fan-in: the new children take a new primitive p, in one
	 * transaction, under faults. */
	OK(sg_prim_create(s, SG_QUADS, &p));
	OK(sg_txn_begin(s));
	for (i = 0; i < APPENDS; i++) {
		size_t np;
		sg_prim got[2];
		long n;
		for (n = 0;; n++) {
			sg_status st;
			sgi_fault_fail_after(n);
			st = sg_node_add_prim(s, kid[i], p);
			sgi_fault_fail_after(-1);
			if (st == SG_OK)
				break;
			assert_int_equal(st, SG_ENOMEM);
			assert_true(n < 100);
			OK(sg_node_get_prims(s, kid[i], got, 2, &np));
			assert_int_equal(np, 1);
		}
	}
	OK(sg_txn_commit(s));
	for (i = 0; i < APPENDS; i++) {
		size_t np;
		sg_prim got[3];
		OK(sg_node_get_prims(s, kid[i], got, 3, &np));
		assert_int_equal(np, 2);
		assert_true(got[1].id == p.id);
	}
	OK(sg_prim_destroy(s, p));
	free(kid);
	fan_free(&f);
}

/* ---------------------------------------------------- readers, writers */
struct rw { sg_scene *s; sg_node g; sg_prim q; _Atomic int stop; _Atomic long frames; };

/* Each transaction adds or removes a child and sets the group's user
 * value to the new count: a reader section that sees both disagree saw
 * two states at once. */
static void *writer(void *a)
{
	struct rw *w = a;
	uint64_t seed = 99;
	sg_node mine[256];
	int n = 0;
	long count = K;
	while (!atomic_load(&w->stop)) {
		TOK(sg_txn_begin(w->s));
		if (n <= 256 - 3 && (n == 0 || sgt_rand_below(&seed, 2))) {
			/* Up to three: the second and third append in place to
			 * the path the first copied (ids.c), next to readers of
			 * the version that shares the rest of it. */
			uint32_t m = 1 + sgt_rand_below(&seed, 3), j;
			for (j = 0; j < m; j++) {
				float t[3] = {(float)sgt_rand_below(&seed, COLS), -2, 0};
				sg_node c;
				TOK(sg_node_create(w->s, &c));
				TOK(sg_node_set_translate(w->s, c, t));
				TOK(sg_node_add_prim(w->s, c, w->q));
				TOK(sg_node_add_child(w->s, w->g, c));
				mine[n++] = c;
				count++;
			}
		} else {
			uint32_t i = sgt_rand_below(&seed, (uint32_t)n);
			TOK(sg_node_remove_child(w->s, w->g, mine[i]));
			TOK(sg_node_destroy(w->s, mine[i]));
			mine[i] = mine[--n];
			count--;
		}
		TOK(sg_node_set_user(w->s, w->g, (uint64_t)count));
		TOK(sg_txn_commit(w->s));
	}
	return NULL;
}

static void *reader(void *a)
{
	struct rw *w = a;
	size_t cap = K + 512, c, i;
	sg_node *got = malloc(cap * sizeof *got);
	TCHECK(got != NULL, "no memory");
	while (got && !atomic_load(&w->stop)) {
		uint64_t user = 0;
		sg_bounds b;
		int below = 0;
		TOK(sg_read_begin(w->s));
		TOK(sg_node_get_children(w->s, w->g, got, cap, &c));
		TOK(sg_node_get_user(w->s, w->g, &user));
		TOK(sg_node_get_bounds(w->s, w->g, &b));
		/* The writer's children sit at y = -2: the bounds reach below -1
		 * exactly when the list holds one of them (after the first K). */
		for (i = K; i < c && i < cap; i++)
			below = 1;
		TOK(sg_read_end(w->s));
		TCHECK(c == user, "a reader section saw %zu children and a count of %llu", c,
		       (unsigned long long)user);
		TCHECK((b.min[1] < -1) == below, "bounds min y %g with %zu children", b.min[1], c);
		atomic_fetch_add(&w->frames, 1);
	}
	free(got);
	return NULL;
}

static void test_readers_see_one_snapshot(void **state)
{
	struct rw w = {.s = *state};
	pthread_t wt, rt[2];
	struct fan f = {0};
	int i;
	w.q = quad(w.s, 0.5f);
	OK(sg_node_create(w.s, &w.g));
	build_fan(w.s, w.g, w.q, &f, K);
	OK(sg_node_set_user(w.s, w.g, K));
	pthread_create(&wt, NULL, writer, &w);
	for (i = 0; i < 2; i++)
		pthread_create(&rt[i], NULL, reader, &w);
	{
		double end = sgt_now() + sgt_seconds(1.5);
		while ((sgt_now() < end || atomic_load(&w.frames) < 20) && sgt_now() < end + 60)
			sgt_sleep_ms(20);
	}
	atomic_store(&w.stop, 1);
	pthread_join(wt, NULL);
	for (i = 0; i < 2; i++)
		pthread_join(rt[i], NULL);
	assert_no_thread_failures();
	fan_free(&f);
}

/* ------------------------------------------------------ frames, writers */
/* K children, all but V hidden by their mask (the view stage still walks
 * every one); each transaction swaps a visible child for a new one, so a
 * frame that drew other than V primitives saw half a transaction. */
#define V 4
struct fw { sg_scene *s; sg_node root, g; sg_prim q; _Atomic int stop, bad; _Atomic long frames; };

static void *frame_writer(void *a)
{
	struct fw *w = a;
	sg_node vis[V];
	size_t n, i;
	uint64_t seed = 5;
	TOK(sg_node_get_children(w->s, w->g, NULL, 0, &n));
	{ /* the visible ones were added last */
		sg_node *all = malloc(n * sizeof *all);
		TOK(sg_node_get_children(w->s, w->g, all, n, &n));
		for (i = 0; i < V; i++)
			vis[i] = all[n - V + i];
		free(all);
	}
	while (!atomic_load(&w->stop)) {
		uint32_t k = sgt_rand_below(&seed, V);
		float t[3] = {sgt_rand_float(&seed, -1, 1), sgt_rand_float(&seed, -1, 1), 0};
		sg_node c;
		TOK(sg_txn_begin(w->s));
		TOK(sg_node_remove_child(w->s, w->g, vis[k]));
		TOK(sg_node_destroy(w->s, vis[k]));
		TOK(sg_node_create(w->s, &c));
		TOK(sg_node_set_translate(w->s, c, t));
		TOK(sg_node_add_prim(w->s, c, w->q));
		TOK(sg_node_add_child(w->s, w->g, c));
		TOK(sg_txn_commit(w->s));
		vis[k] = c;
		sgt_sleep_ms(1);
	}
	return NULL;
}

static void *frame_reader(void *a)
{
	struct fw *w = a;
	sg_pipe_config c;
	sg_pipe *p;
	sg_pipe_config_default(&c, 48, 36);
	c.mode = SG_MODE_SERIAL;
	TOK(sg_pipe_create(w->s, &c, &p));
	while (!atomic_load(&w->stop)) {
		sg_pipe_stats st;
		TOK(sg_pipe_frame(p, w->root));
		TOK(sg_pipe_stats_get(p, &st));
		if (st.draws != V) {
			atomic_fetch_add(&w->bad, 1);
			TCHECK(0, "a frame drew %llu of the %d visible children", (unsigned long long)st.draws, V);
		}
		atomic_fetch_add(&w->frames, 1);
	}
	TOK(sg_pipe_destroy(p));
	return NULL;
}

static void test_frames_see_one_snapshot(void **state)
{
	struct fw w = {.s = *state};
	pthread_t wt, rt;
	size_t i;
	sg_camera3d cam;
	memset(&cam, 0, sizeof cam);
	cam.eye[2] = 7;
	cam.up[1] = 1;
	cam.fovy_deg = 45;
	cam.znear = 0.1f;
	cam.zfar = 1000;
	OK(sg_node_create(w.s, &w.root));
	OK(sg_node_set_camera3d(w.s, w.root, &cam));
	OK(sg_node_create(w.s, &w.g));
	OK(sg_node_add_child(w.s, w.root, w.g));
	w.q = quad(w.s, 0.2f);
	for (i = 0; i < K + V; i++) {
		float t[3] = {(float)(i % 5) * 0.2f - 0.4f, (float)(i % 7) * 0.2f - 0.6f, 0};
		sg_node c;
		if (i % 1024 == 0)
			OK(sg_txn_begin(w.s));
		c = child_at(w.s, w.q, t);
		if (i < K)
			OK(sg_node_set_mask(w.s, c, 0));
		OK(sg_node_add_child(w.s, w.g, c));
		if (i % 1024 == 1023 || i == K + V - 1)
			OK(sg_txn_commit(w.s));
	}
	pthread_create(&wt, NULL, frame_writer, &w);
	pthread_create(&rt, NULL, frame_reader, &w);
	{
		double end = sgt_now() + sgt_seconds(1.5);
		while ((sgt_now() < end || atomic_load(&w.frames) < 10) && sgt_now() < end + 60)
			sgt_sleep_ms(20);
	}
	atomic_store(&w.stop, 1);
	pthread_join(wt, NULL);
	pthread_join(rt, NULL);
	assert_no_thread_failures();
	assert_true(atomic_load(&w.frames) >= 10);
	assert_int_equal(atomic_load(&w.bad), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_fan_out, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_fan_in, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_faults_on_huge_lists, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_appends_in_one_txn, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_readers_see_one_snapshot, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_frames_see_one_snapshot, sgt_setup_scene, sgt_teardown_scene),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
