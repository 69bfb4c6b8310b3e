/*
 * test_scene.c — sg/scene.h and sg/status.h: scene life cycle, pool policy
 * (SG_EFULL, growth by blocks), statistics, quiesce, stale handles after
 * slot reuse, backend name, sg_strerror and sg_errmsg.
 */
#include "sgt.h"
#include "internal.h" /* only for the attached-pipes refusal (s->pipes) */

static void test_config_default(void **state)
{
	sg_scene_config c;
	(void)state;
	memset(&c, 0xab, sizeof c);
	sg_scene_config_default(&c);
	assert_int_equal(c.nodes.initial, 1024);
	assert_int_equal(c.nodes.block, 1024);
	assert_int_equal(c.nodes.max, SG_POOL_SLOT_LIMIT);
	assert_int_equal(c.nodes.grow, 1);
	assert_memory_equal(&c.nodes, &c.prims, sizeof c.nodes);
	assert_memory_equal(&c.nodes, &c.textures, sizeof c.nodes);
	sg_scene_config_default(NULL); /* accepted, does nothing */
}

static void test_create_destroy(void **state)
{
	sg_scene *s = (sg_scene *)(uintptr_t)0x1234, *s2 = NULL;
	sg_scene_config c;
	sg_scene_stats st;
	(void)state;
	EXPECT(SG_EINVAL, sg_scene_create(NULL, NULL));
	sg_scene_config_default(&c);
	EXPECT(SG_EINVAL, sg_scene_create(&c, NULL));

	OK(sg_scene_create(NULL, &s));
	assert_non_null(s);
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.nodes, 0);
	assert_int_equal(st.prims, 0);
	assert_int_equal(st.textures, 0);
	assert_int_equal(st.node_slots, 1024);
	assert_int_equal(st.prim_slots, 1024);
	assert_int_equal(st.texture_slots, 1024);
	assert_int_equal(st.versions_live, 0);
	assert_int_equal(st.retired_pending, 0);
	assert_int_equal(st.commits, 0);
	OK(sg_scene_destroy(s));

	OK(sg_scene_create(&c, &s2));
	OK(sg_scene_destroy(s2));
	OK(sg_scene_destroy(NULL));
}

/* Every malformed pool configuration is refused, and *out is untouched. */
static void test_create_bad_config(void **state)
{
	static const sg_pool_config bad[] = {
		{.initial = 0, .block = 16, .max = 0, .grow = 1},                 /* max 0 */
		{.initial = 32, .block = 16, .max = 16, .grow = 1},               /* initial > max */
		{.initial = 16, .block = 0, .max = 64, .grow = 1},                /* grows by 0 */
		{.initial = 16, .block = 16, .max = SG_POOL_SLOT_LIMIT + 1, .grow = 1}, /* beyond the slot space */
		{.initial = 16, .block = 16, .max = UINT32_MAX, .grow = 0},
	};
	size_t i;
	int which;
	(void)state;
	for (i = 0; i < sizeof bad / sizeof bad[0]; i++)
		for (which = 0; which < 3; which++) {
			sg_scene_config c;
			sg_scene *s = (sg_scene *)(uintptr_t)0x1234;
			sg_scene_config_default(&c);
			*(which == 0 ? &c.nodes : which == 1 ? &c.prims : &c.textures) = bad[i];
			EXPECT(SG_EINVAL, sg_scene_create(&c, &s));
			assert_ptr_equal(s, (sg_scene *)(uintptr_t)0x1234);
			assert_non_null(strstr(sg_errmsg(), "sg_scene_create"));
		}
	/* block 0 is fine when the pool never grows; initial 0 is fine too. */
	{
		sg_scene_config c;
		sg_scene *s = NULL;
		sg_node n;
		sg_scene_config_default(&c);
		c.nodes = (sg_pool_config){.initial = 4, .block = 0, .max = 4, .grow = 0};
		c.prims = (sg_pool_config){.initial = 0, .block = 8, .max = 8, .grow = 1};
		OK(sg_scene_create(&c, &s));
		OK(sg_node_create(s, &n));
		OK(sg_node_destroy(s, n));
		sgt_scene_empty_and_free(s);
	}
}

static void test_destroy_refusals(void **state)
{
	sg_scene *s = sgt_scene_new();
	sg_node n;
	(void)state;
	OK(sg_node_create(s, &n));
	/* Inside a transaction or a reader section the scene is in use. */
	OK(sg_txn_begin(s));
	EXPECT(SG_ESTATE, sg_scene_destroy(s));
	OK(sg_txn_commit(s));
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_scene_destroy(s));
	OK(sg_read_end(s));
	/* A pipe attached: refused, nothing freed (the scene still works). */
	atomic_fetch_add(&s->pipes, 1);
	EXPECT(SG_EBUSY, sg_scene_destroy(s));
	atomic_fetch_sub(&s->pipes, 1);
	OK(sg_node_set_name(s, n, "still here"));
	OK(sg_scene_destroy(s)); /* with live objects: frees them */
}

static void test_backend_name(void **state)
{
	const char *b = sg_backend_name();
	(void)state;
	assert_non_null(b);
	assert_true(strcmp(b, "mutex") == 0 || strcmp(b, "rcu") == 0 || strcmp(b, "epoch") == 0);
	print_message("backend: %s\n", b);
}

/* The one place a backend's name may be compared: to check that what it
 * promises is what each backend is documented to promise (sg/scene.h). */
static void test_backend_caps(void **state)
{
	unsigned c = sg_backend_caps();
	(void)state;
	assert_int_equal(c & ~(unsigned)SG_CAP_WRITERS_OVERLAP_READERS, 0);
	assert_int_equal(!!(c & SG_CAP_WRITERS_OVERLAP_READERS), strcmp(sg_backend_name(), "mutex") != 0);
}

static void test_quiesce(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_scene_stats st;
	int i;
	EXPECT(SG_EINVAL, sg_scene_quiesce(NULL));
	OK(sg_scene_quiesce(s)); /* nothing retired: returns at once */
	OK(sg_node_create(s, &n));
	for (i = 0; i < 50; i++)
		OK(sg_node_set_user(s, n, (uint64_t)i));
	OK(sg_scene_quiesce(s));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.versions_live, 1);
	assert_int_equal(st.retired_pending, 0);
	OK(sg_txn_begin(s));
	EXPECT(SG_ESTATE, sg_scene_quiesce(s));
	OK(sg_txn_abort(s));
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_scene_quiesce(s));
	OK(sg_read_end(s));
	OK(sg_node_destroy(s, n));
	OK(sg_scene_quiesce(s));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.nodes, 0);
	assert_int_equal(st.versions_live, 0);
}

static void test_stats(void **state)
{
	sg_scene *s = *state;
	sg_scene_stats st, before;
	sg_node n;
	sg_prim p;
	sg_texture t;
	uint32_t px = 0xff00ff00u;
	EXPECT(SG_EINVAL, sg_scene_stats_get(NULL, &st));
	EXPECT(SG_EINVAL, sg_scene_stats_get(s, NULL));
	OK(sg_scene_stats_get(s, &before));
	OK(sg_node_create(s, &n));
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.nodes, before.nodes + 1);
	assert_int_equal(st.prims, before.prims + 1);
	assert_int_equal(st.textures, before.textures + 1);
	assert_int_equal(st.commits, before.commits + 3);
	assert_true(st.seq > before.seq);
	assert_int_equal(st.versions_live, before.versions_live + 3);
	/* A refused call commits nothing. */
	before = st;
	EXPECT(SG_EINVAL, sg_node_set_name(s, n, NULL));
	EXPECT(SG_ESTALE, sg_node_set_name(s, SG_NULL_NODE, "x"));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.commits, before.commits);
	assert_int_equal(st.seq, before.seq);
	/* One transaction, one commit, one seq step. */
	OK(sg_txn_begin(s));
	OK(sg_node_set_name(s, n, "a"));
	OK(sg_node_set_user(s, n, 7));
	OK(sg_prim_set_texture(s, p, t));
	OK(sg_txn_commit(s));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.commits, before.commits + 1);
	assert_int_equal(st.seq, before.seq + 1);
	/* Refused inside a transaction or reader section, out untouched. */
	memset(&before, 0x5a, sizeof before);
	st = before;
	OK(sg_txn_begin(s));
	EXPECT(SG_ESTATE, sg_scene_stats_get(s, &st));
	assert_memory_equal(&st, &before, sizeof st);
	OK(sg_txn_abort(s));
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_scene_stats_get(s, &st));
	assert_memory_equal(&st, &before, sizeof st);
	OK(sg_read_end(s));
	OK(sg_node_destroy(s, n));
	OK(sg_prim_destroy(s, p));
	OK(sg_texture_destroy(s, t));
	OK(sg_scene_quiesce(s));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.nodes + st.prims + st.textures, 0);
	assert_int_equal(st.versions_live, 0);
}

/* grow = 0: the pool answers SG_EFULL at its initial size, for each kind,
 * and the refused creation changes nothing. */
/* sg_scene_stats_get waits for no writer and no frame: while another
 * thread holds a transaction open (or, on mutex, a reader section, which
 * excludes writers there), a stats call from a third thread returns, and
 * shows the counters as of the last transaction's end.  The call runs in
 * its own thread with a deadline, so that a call that waits fails the
 * test instead of hanging it. */
struct holder {
	sg_scene *s;
	int reader;                 /* hold a reader section instead */
	pthread_mutex_t mtx;
	pthread_cond_t cond;
	int holding, release, polled;
	sg_scene_stats st;
	sg_status st_rc;
	sg_node made;
};

static void *hold_main(void *arg)
{
	struct holder *h = arg;
	sg_status st = h->reader ? sg_read_begin(h->s) : sg_txn_begin(h->s);
	if (st == SG_OK && !h->reader)
		st = sg_node_create(h->s, &h->made); /* uncommitted: not in the counters */
	pthread_mutex_lock(&h->mtx);
	h->holding = st == SG_OK ? 1 : -1;
	pthread_cond_broadcast(&h->cond);
	while (!h->release)
		pthread_cond_wait(&h->cond, &h->mtx);
	pthread_mutex_unlock(&h->mtx);
	if (st == SG_OK)
		st = h->reader ? sg_read_end(h->s) : sg_txn_commit(h->s);
	return (void *)(intptr_t)st;
}

static void *poll_main(void *arg)
{
	struct holder *h = arg;
	sg_status st = sg_scene_stats_get(h->s, &h->st);
	pthread_mutex_lock(&h->mtx);
	h->st_rc = st;
	h->polled = 1;
	pthread_cond_broadcast(&h->cond);
	pthread_mutex_unlock(&h->mtx);
	return NULL;
}

static void stats_while_held(sg_scene *s, int reader)
{
	struct holder h = {.s = s, .reader = reader};
	sg_scene_stats before, after;
	pthread_t ht, pt;
	struct timespec dl;
	void *hrc;
	int waited_out = 0;
	pthread_mutex_init(&h.mtx, NULL);
	pthread_cond_init(&h.cond, NULL);
	OK(sg_scene_stats_get(s, &before));
	assert_int_equal(pthread_create(&ht, NULL, hold_main, &h), 0);
	pthread_mutex_lock(&h.mtx);
	while (!h.holding)
		pthread_cond_wait(&h.cond, &h.mtx);
	pthread_mutex_unlock(&h.mtx);
	assert_int_equal(h.holding, 1);
	assert_int_equal(pthread_create(&pt, NULL, poll_main, &h), 0);
	clock_gettime(CLOCK_REALTIME, &dl);
	dl.tv_sec += 10; /* generous for TSan on a loaded machine; a waiting call never returns */
	pthread_mutex_lock(&h.mtx);
	while (!h.polled && !waited_out)
		waited_out = pthread_cond_timedwait(&h.cond, &h.mtx, &dl) != 0;
	h.release = 1; /* either way, let the holder finish (a waiting poll then returns) */
	pthread_cond_broadcast(&h.cond);
	pthread_mutex_unlock(&h.mtx);
	pthread_join(pt, NULL);
	pthread_join(ht, &hrc);
	assert_int_equal((sg_status)(intptr_t)hrc, SG_OK);
	assert_false(waited_out);
	OK(h.st_rc);
	assert_int_equal(h.st.nodes, before.nodes);
	assert_int_equal(h.st.commits, before.commits);
	assert_int_equal(h.st.seq, before.seq);
	OK(sg_scene_stats_get(s, &after));
	assert_int_equal(after.nodes, before.nodes + !reader);
	assert_int_equal(after.commits, before.commits + !reader);
	if (!reader)
		OK(sg_node_destroy(s, h.made));
	pthread_cond_destroy(&h.cond);
	pthread_mutex_destroy(&h.mtx);
}

static void test_stats_no_wait(void **state)
{
	stats_while_held(*state, 0);
	stats_while_held(*state, 1);
}

static void test_pool_full(void **state)
{
	sg_scene_config c;
	sg_scene *s;
	sg_scene_stats a, b;
	sg_node n[4], extra = {0x77};
	sg_prim p[4], pextra = {0x77};
	sg_texture t[4], textra = {0x77};
	uint32_t px = 0;
	struct sgt_freecount fc = {0};
	int i;
	(void)state;
	sg_scene_config_default(&c);
	c.nodes = c.prims = c.textures = (sg_pool_config){.initial = 4, .block = 4, .max = 64, .grow = 0};
	OK(sg_scene_create(&c, &s));
	for (i = 0; i < 4; i++) {
		OK(sg_node_create(s, &n[i]));
		OK(sg_prim_create(s, SG_TRIANGLES, &p[i]));
		OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t[i]));
	}
	OK(sg_scene_stats_get(s, &a));
	EXPECT(SG_EFULL, sg_node_create(s, &extra));
	assert_non_null(strstr(sg_errmsg(), "full"));
	EXPECT(SG_EFULL, sg_prim_create(s, SG_TRIANGLES, &pextra));
	fc.expect = &px;
	EXPECT(SG_EFULL, sg_texture_create(s, 1, 1, &px, SG_BORROW, sgt_count_free, &fc, &textra));
	assert_int_equal(fc.calls, 1); /* borrowed data of a failed call is freed */
	assert_int_equal(fc.wrong, 0);
	assert_int_equal(extra.id, 0x77);
	assert_int_equal(pextra.id, 0x77);
	assert_int_equal(textra.id, 0x77);
	OK(sg_scene_stats_get(s, &b));
	assert_int_equal(b.nodes, a.nodes);
	assert_int_equal(b.node_slots, 4);
	assert_int_equal(b.commits, a.commits);
	/* Inside a transaction too, and the transaction stays usable. */
	OK(sg_txn_begin(s));
	EXPECT(SG_EFULL, sg_node_create(s, &extra));
	OK(sg_node_set_name(s, n[0], "n0"));
	OK(sg_txn_commit(s));
	/* A destroyed object's slot comes back once readers are done with it. */
	OK(sg_node_destroy(s, n[3]));
	OK(sg_prim_destroy(s, p[3]));
	OK(sg_texture_destroy(s, t[3]));
	OK(sg_scene_quiesce(s));
	OK(sg_node_create(s, &n[3]));
	OK(sg_prim_create(s, SG_TRIANGLES, &p[3]));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t[3]));
	EXPECT(SG_EFULL, sg_node_create(s, &extra));
	/* Created and aborted: the slot is free again at once. */
	OK(sg_node_destroy(s, n[2]));
	OK(sg_scene_quiesce(s));
	OK(sg_txn_begin(s));
	OK(sg_node_create(s, &n[2]));
	OK(sg_txn_abort(s));
	OK(sg_node_create(s, &n[2]));
	for (i = 0; i < 4; i++) {
		OK(sg_node_destroy(s, n[i]));
		OK(sg_prim_destroy(s, p[i]));
		OK(sg_texture_destroy(s, t[i]));
	}
	sgt_scene_empty_and_free(s);
}

/* grow = 1: the pool grows by `block` slots up to `max`, then SG_EFULL. */
static void test_pool_growth(void **state)
{
	sg_scene_config c;
	sg_scene *s;
	sg_scene_stats st;
	sg_node n[2100];
	uint32_t i;
	(void)state;
	sg_scene_config_default(&c);
	c.nodes = (sg_pool_config){.initial = 4, .block = 4, .max = 10, .grow = 1};
	/* Blocks past one storage block (1024 slots): growth allocates more. */
	c.prims = (sg_pool_config){.initial = 1000, .block = 1000, .max = 2100, .grow = 1};
	OK(sg_scene_create(&c, &s));
	for (i = 0; i < 10; i++) {
		OK(sg_node_create(s, &n[i]));
		OK(sg_scene_stats_get(s, &st));
		assert_int_equal(st.node_slots, i < 4 ? 4 : i < 8 ? 8 : 10);
		assert_int_equal(st.nodes, i + 1);
	}
	EXPECT(SG_EFULL, sg_node_create(s, &n[10]));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(st.node_slots, 10);
	/* Distinct handles, all alive. */
	for (i = 0; i < 10; i++) {
		uint32_t j;
		OK(sg_node_set_user(s, n[i], i));
		for (j = 0; j < i; j++)
			assert_true(n[i].id != n[j].id);
	}
	for (i = 0; i < 10; i++)
		OK(sg_node_destroy(s, n[i]));
	{
		sg_prim p[2101];
		for (i = 0; i < 2100; i++)
			OK(sg_prim_create(s, SG_POINTS, &p[i]));
		EXPECT(SG_EFULL, sg_prim_create(s, SG_POINTS, &p[2100]));
		OK(sg_scene_stats_get(s, &st));
		assert_int_equal(st.prim_slots, 2100);
		assert_int_equal(st.prims, 2100);
		for (i = 0; i < 2100; i++) {
			sg_prim_type ty;
			OK(sg_prim_get_type(s, p[i], &ty));
			OK(sg_prim_destroy(s, p[i]));
		}
	}
	sgt_scene_empty_and_free(s);
}

/* A destroyed object's handle stays stale after its slot holds a new
 * object, for every kind; the new object's handle is not the old one. */
static void test_stale_after_reuse(void **state)
{
	sg_scene *s = *state;
	sg_node a, b;
	sg_prim p, q;
	sg_texture t, u;
	uint32_t px = 1;
	uint64_t v;
	char name[8];
	OK(sg_node_create(s, &a));
	OK(sg_prim_create(s, SG_LINES, &p));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t));
	OK(sg_node_destroy(s, a));
	OK(sg_prim_destroy(s, p));
	OK(sg_texture_destroy(s, t));
	/* Stale at once, before reclamation. */
	EXPECT(SG_ESTALE, sg_node_get_user(s, a, &v));
	EXPECT(SG_ESTALE, sg_node_set_user(s, a, 1));
	EXPECT(SG_ESTALE, sg_node_destroy(s, a));
	EXPECT(SG_ESTALE, sg_prim_destroy(s, p));
	EXPECT(SG_ESTALE, sg_texture_destroy(s, t));
	OK(sg_scene_quiesce(s));
	OK(sg_node_create(s, &b));
	OK(sg_prim_create(s, SG_LINES, &q));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &u));
	/* The slot was reused (low 32 bits name the slot), the handle differs. */
	assert_int_equal((uint32_t)a.id, (uint32_t)b.id);
	assert_int_equal((uint32_t)p.id, (uint32_t)q.id);
	assert_int_equal((uint32_t)t.id, (uint32_t)u.id);
	assert_true(a.id != b.id && p.id != q.id && t.id != u.id);
	OK(sg_node_set_name(s, b, "new"));
	EXPECT(SG_ESTALE, sg_node_get_name(s, a, name, sizeof name));
	EXPECT(SG_ESTALE, sg_node_set_name(s, a, "old"));
	EXPECT(SG_ESTALE, sg_node_add_child(s, b, a));
	EXPECT(SG_ESTALE, sg_node_destroy(s, a));
	EXPECT(SG_ESTALE, sg_prim_get_key(s, p, &v));
	EXPECT(SG_ESTALE, sg_prim_destroy(s, p));
	EXPECT(SG_ESTALE, sg_node_add_prim(s, b, p));
	EXPECT(SG_ESTALE, sg_texture_get_keys(s, t, &v, &v));
	EXPECT(SG_ESTALE, sg_texture_destroy(s, t));
	EXPECT(SG_ESTALE, sg_prim_set_texture(s, q, t));
	/* Inside a reader section and inside a transaction, the same. */
	OK(sg_read_begin(s));
	EXPECT(SG_ESTALE, sg_node_get_name(s, a, name, sizeof name));
	OK(sg_node_get_name(s, b, name, sizeof name));
	assert_string_equal(name, "new");
	OK(sg_read_end(s));
	OK(sg_txn_begin(s));
	EXPECT(SG_ESTALE, sg_node_get_name(s, a, name, sizeof name));
	EXPECT(SG_ESTALE, sg_node_set_user(s, a, 3));
	OK(sg_txn_commit(s));
	/* Reused again through an aborted creation. */
	OK(sg_node_destroy(s, b));
	OK(sg_scene_quiesce(s));
	{
		sg_node c, d;
		OK(sg_txn_begin(s));
		OK(sg_node_create(s, &c));
		OK(sg_txn_abort(s));
		EXPECT(SG_ESTALE, sg_node_set_user(s, c, 1));
		OK(sg_node_create(s, &d));
		assert_int_equal((uint32_t)c.id, (uint32_t)d.id);
		assert_true(c.id != d.id);
		EXPECT(SG_ESTALE, sg_node_get_user(s, c, &v));
		EXPECT(SG_ESTALE, sg_node_get_user(s, b, &v));
		OK(sg_node_get_user(s, d, &v));
		OK(sg_node_destroy(s, d));
	}
	OK(sg_prim_destroy(s, q));
	OK(sg_texture_destroy(s, u));
}

/* Made-up handles: slot beyond the pool, slot in range with a wrong
 * generation, all bits set, and a handle of one kind used as another. */
static void test_made_up_handles(void **state)
{
	sg_scene *s = *state;
	sg_node real;
	uint64_t v;
	static const uint64_t fake[] = {
		0,
		1,                        /* slot 0, generation 0 (never used) */
		0x0000000100000400ULL,    /* slot 1023 */
		0x00000001000fffffULL,    /* far beyond the pool */
		0xffffffffffffffffULL,
		0x00000000ffffffffULL,
	};
	size_t i;
	OK(sg_node_create(s, &real));
	for (i = 0; i < sizeof fake / sizeof fake[0]; i++) {
		sg_node n = {fake[i]};
		sg_prim p = {fake[i]};
		sg_texture t = {fake[i]};
		EXPECT(SG_ESTALE, sg_node_get_user(s, n, &v));
		EXPECT(SG_ESTALE, sg_node_set_user(s, n, 1));
		EXPECT(SG_ESTALE, sg_node_destroy(s, n));
		EXPECT(SG_ESTALE, sg_node_add_child(s, real, n));
		EXPECT(SG_ESTALE, sg_prim_get_key(s, p, &v));
		EXPECT(SG_ESTALE, sg_prim_destroy(s, p));
		EXPECT(SG_ESTALE, sg_texture_get_keys(s, t, &v, &v));
		EXPECT(SG_ESTALE, sg_texture_destroy(s, t));
	}
	/* The live handle with the generation changed. */
	{
		sg_node n = {real.id + (1ULL << 32)};
		EXPECT(SG_ESTALE, sg_node_get_user(s, n, &v));
		EXPECT(SG_ESTALE, sg_node_set_user(s, n, 9));
		OK(sg_node_get_user(s, real, &v));
		assert_int_equal(v, 0);
	}
	OK(sg_node_destroy(s, real));
}

/*
 * Every call that takes a handle, with otherwise valid arguments, answers
 * `want` for handle h.  Used with null, made-up, destroyed and reused-slot
 * handles (SG_ESTALE), with `live` and `lp`/`lt` as the live other party.
 */
static void node_calls(sg_scene *s, sg_node h, sg_node live, sg_prim lp, int want)
{
	char name[SG_NAME_MAX];
	float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, v3[3] = {1, 1, 1}, q[4] = {0, 0, 0, 1};
	float lod[2] = {1, 2}, rgba[4] = {0, 0, 0, 1}, plane[4] = {0, 1, 0, 0};
	sg_node l[4];
	sg_prim pl[4];
	size_t c;
	sg_bounds b;
	uint32_t mask;
	sg_node_kind kind;
	uint64_t u;
	sg_camera3d cam;
	sg_camera2d cam2 = {0, 1, 0, 1};
	sg_light light;
	sg_fog fog = {SG_FOG_LINEAR, 1, 2, 0, {0, 0, 0, 1}};
	sg_props props;
	memset(&cam, 0, sizeof cam);
	cam.eye[2] = 1;
	cam.up[1] = 1;
	cam.fovy_deg = 40;
	cam.znear = 1;
	cam.zfar = 2;
	memset(&light, 0, sizeof light);
	memset(&props, 0, sizeof props);
	EXPECT(want, sg_node_destroy(s, h));
	EXPECT(want, sg_node_add_child(s, h, live));
	EXPECT(want, sg_node_add_child(s, live, h));
	EXPECT(want, sg_node_remove_child(s, h, live));
	EXPECT(want, sg_node_remove_child(s, live, h));
	EXPECT(want, sg_node_add_prim(s, h, lp));
	EXPECT(want, sg_node_remove_prim(s, h, lp));
	EXPECT(want, sg_node_merge(s, h, live));
	EXPECT(want, sg_node_merge(s, live, h));
	EXPECT(want, sg_node_get_children(s, h, l, 4, &c));
	EXPECT(want, sg_node_get_parents(s, h, l, 4, &c));
	EXPECT(want, sg_node_get_prims(s, h, pl, 4, &c));
	EXPECT(want, sg_node_set_name(s, h, "x"));
	EXPECT(want, sg_node_get_name(s, h, name, sizeof name));
	EXPECT(want, sg_node_set_matrix(s, h, m));
	EXPECT(want, sg_node_set_translate(s, h, v3));
	EXPECT(want, sg_node_set_rotate(s, h, 1, v3));
	EXPECT(want, sg_node_set_rotate_quat(s, h, q));
	EXPECT(want, sg_node_set_scale(s, h, v3));
	EXPECT(want, sg_node_get_local_matrix(s, h, m));
	EXPECT(want, sg_node_get_bounds(s, h, &b));
	EXPECT(want, sg_node_set_mask(s, h, 0));
	EXPECT(want, sg_node_get_mask(s, h, &mask));
	EXPECT(want, sg_node_set_switch(s, h, 0));
	EXPECT(want, sg_node_set_lod(s, h, SG_LOD_DISTANCE, lod, 2));
	EXPECT(want, sg_node_set_group(s, h));
	EXPECT(want, sg_node_get_kind(s, h, &kind));
	EXPECT(want, sg_node_set_user(s, h, 1));
	EXPECT(want, sg_node_get_user(s, h, &u));
	EXPECT(want, sg_node_lock(s, h));
	EXPECT(want, sg_node_trylock(s, h));
	EXPECT(want, sg_node_unlock(s, h));
	EXPECT(want, sg_node_set_camera3d(s, h, &cam));
	EXPECT(want, sg_node_get_camera3d(s, h, &cam));
	EXPECT(want, sg_node_set_camera2d(s, h, &cam2));
	EXPECT(want, sg_node_set_light(s, h, 0, &light));
	EXPECT(want, sg_node_set_background(s, h, rgba));
	EXPECT(want, sg_node_set_fog(s, h, &fog));
	EXPECT(want, sg_node_set_clip_plane(s, h, 0, plane));
	EXPECT(want, sg_node_set_props(s, h, &props));
	EXPECT(want, sg_node_get_props(s, h, &props));
	EXPECT(want, sg_node_set_view_callbacks(s, h, NULL, NULL, NULL));
	EXPECT(want, sg_node_set_render_callbacks(s, h, NULL, NULL, NULL));
	EXPECT(want, sg_node_set_switch_callback(s, h, NULL, NULL));
}

static void prim_calls(sg_scene *s, sg_prim h, sg_node ln, sg_texture lt, int want)
{
	float pos[3] = {0, 0, 0}, mn[3], mx[3];
	uint32_t c;
	sg_prim_type ty;
	uint64_t k;
	EXPECT(want, sg_prim_destroy(s, h));
	EXPECT(want, sg_prim_set_array(s, h, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	EXPECT(want, sg_prim_edit_array(s, h, SG_ATTR_POSITION, 0, pos, 1));
	EXPECT(want, sg_prim_get_count(s, h, SG_ATTR_POSITION, &c));
	EXPECT(want, sg_prim_read_array(s, h, SG_ATTR_POSITION, 0, pos, 0));
	EXPECT(want, sg_prim_set_texture(s, h, lt));
	EXPECT(want, sg_prim_get_type(s, h, &ty));
	EXPECT(want, sg_prim_get_key(s, h, &k));
	EXPECT(want, sg_prim_get_bounds(s, h, mn, mx));
	EXPECT(want, sg_node_add_prim(s, ln, h));
	EXPECT(want, sg_node_remove_prim(s, ln, h));
}

static void texture_calls(sg_scene *s, sg_texture h, sg_prim lp, int want)
{
	uint32_t px = 0;
	sg_texture_params tp = {0};
	int w, hh;
	uint64_t a, b;
	EXPECT(want, sg_texture_destroy(s, h));
	EXPECT(want, sg_texture_set_image(s, h, 1, 1, &px, SG_COPY, NULL, NULL));
	EXPECT(want, sg_texture_set_params(s, h, &tp));
	EXPECT(want, sg_texture_get_params(s, h, &tp));
	EXPECT(want, sg_texture_get_size(s, h, &w, &hh));
	EXPECT(want, sg_texture_get_keys(s, h, &a, &b));
	if (h.id) /* the null texture handle clears a prim's texture: not an error */
		EXPECT(want, sg_prim_set_texture(s, lp, h));
}

/* Every handle-taking call, with each kind of bad handle: SG_ESTALE, and
 * the live objects around are unchanged; also inside a reader section and
 * inside a transaction (getters only in the section: writers answer
 * SG_ESTATE there, which test_txn checks). */
static void test_stale_every_call(void **state)
{
	sg_scene *s = *state;
	sg_node ln, dn, rn;
	sg_prim lp, dp, rp;
	sg_texture lt, dt, rt;
	uint32_t px = 0;
	struct sgt_buf d0 = {0}, d1 = {0};
	int v, inside;
	OK(sg_node_create(s, &ln));
	OK(sg_prim_create(s, SG_POINTS, &lp));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &lt));
	OK(sg_node_create(s, &dn));
	OK(sg_prim_create(s, SG_POINTS, &dp));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &dt));
	OK(sg_node_destroy(s, dn));
	OK(sg_prim_destroy(s, dp));
	OK(sg_texture_destroy(s, dt));
	OK(sg_scene_quiesce(s));
	/* Reused slots: the destroyed handles' slots now hold new objects. */
	OK(sg_node_create(s, &rn));
	OK(sg_prim_create(s, SG_POINTS, &rp));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &rt));
	assert_int_equal((uint32_t)rn.id, (uint32_t)dn.id);
	assert_int_equal((uint32_t)rp.id, (uint32_t)dp.id);
	assert_int_equal((uint32_t)rt.id, (uint32_t)dt.id);
	{
		sg_node nodes[2] = {ln, rn};
		sg_prim prims[2] = {lp, rp};
		sg_texture texs[2] = {lt, rt};
		sgt_digest(s, nodes, 2, prims, 2, texs, 2, &d0);
		for (inside = 0; inside < 2; inside++)
			for (v = 0; v < 4; v++) {
				uint64_t id = v == 0 ? 0 : v == 1 ? 0x00000007000003ffULL : 0;
				sg_node n = {v == 2 ? dn.id : id};
				sg_prim p = {v == 2 ? dp.id : id};
				sg_texture t = {v == 2 ? dt.id : id};
				if (v == 3) { /* the live handles with another generation */
					n.id = rn.id + (5ULL << 32);
					p.id = rp.id + (5ULL << 32);
					t.id = rt.id + (5ULL << 32);
				}
				if (inside)
					OK(sg_txn_begin(s));
				node_calls(s, n, ln, lp, SG_ESTALE);
				prim_calls(s, p, ln, lt, SG_ESTALE);
				texture_calls(s, t, lp, SG_ESTALE);
				if (inside)
					OK(sg_txn_commit(s));
			}
		sgt_digest(s, nodes, 2, prims, 2, texs, 2, &d1);
		assert_true(sgt_buf_eq(&d0, &d1));
	}
	/* Getters inside a reader section. */
	{
		uint64_t u;
		float m[16];
		int w, h;
		OK(sg_read_begin(s));
		EXPECT(SG_ESTALE, sg_node_get_user(s, dn, &u));
		EXPECT(SG_ESTALE, sg_node_get_local_matrix(s, dn, m));
		EXPECT(SG_ESTALE, sg_prim_get_key(s, dp, &u));
		EXPECT(SG_ESTALE, sg_texture_get_size(s, dt, &w, &h));
		OK(sg_node_get_user(s, rn, &u));
		OK(sg_read_end(s));
	}
	free(d0.p);
	free(d1.p);
	OK(sg_node_destroy(s, ln));
	OK(sg_node_destroy(s, rn));
	OK(sg_prim_destroy(s, lp));
	OK(sg_prim_destroy(s, rp));
	OK(sg_texture_destroy(s, lt));
	OK(sg_texture_destroy(s, rt));
}

static void test_strerror(void **state)
{
	int i, j;
	(void)state;
	for (i = 0; i < SG_STATUS_COUNT; i++) {
		const char *m = sg_strerror(i);
		assert_non_null(m);
		assert_true(strlen(m) > 0);
		assert_string_not_equal(m, "unknown status");
		for (j = 0; j < i; j++)
			assert_string_not_equal(m, sg_strerror(j));
	}
	assert_string_equal(sg_strerror(SG_OK), "ok");
	assert_string_equal(sg_strerror(SG_STATUS_COUNT), "unknown status");
	assert_string_equal(sg_strerror(-1), "unknown status");
	assert_string_equal(sg_strerror(1 << 30), "unknown status");
}

static void *errmsg_thread(void *arg)
{
	const char **out = arg;
	/* Another thread's failures are not ours. */
	out[0] = sg_errmsg() && sg_errmsg()[0] == '\0' ? "empty" : "not empty";
	sg_node_set_name(NULL, SG_NULL_NODE, "x");
	out[1] = strstr(sg_errmsg(), "scene is NULL") ? "set" : "unset";
	return NULL;
}

static void test_errmsg(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	const char *res[2];
	pthread_t th;
	assert_non_null(sg_errmsg());
	EXPECT(SG_ESTALE, sg_node_set_name(s, SG_NULL_NODE, "x"));
	assert_non_null(strstr(sg_errmsg(), "sg_node_set_name"));
	assert_non_null(strstr(sg_errmsg(), sg_strerror(SG_ESTALE)));
	OK(sg_node_create(s, &n));
	EXPECT(SG_ECYCLE, sg_node_add_child(s, n, n));
	assert_non_null(strstr(sg_errmsg(), "sg_node_add_child"));
	assert_non_null(strstr(sg_errmsg(), sg_strerror(SG_ECYCLE)));
	/* A successful call leaves the last message alone. */
	OK(sg_node_set_name(s, n, "fine"));
	assert_non_null(strstr(sg_errmsg(), "sg_node_add_child"));
	/* Per thread. */
	assert_int_equal(pthread_create(&th, NULL, errmsg_thread, res), 0);
	pthread_join(th, NULL);
	assert_string_equal(res[0], "empty");
	assert_string_equal(res[1], "set");
	assert_non_null(strstr(sg_errmsg(), "sg_node_add_child"));
	EXPECT(SG_EINVAL, sg_node_create(NULL, &n));
	assert_non_null(strstr(sg_errmsg(), "scene is NULL"));
	OK(sg_node_destroy(s, n));
}

/* Two scenes are independent: handles of one are nothing in the other,
 * and a transaction or reader section on one refuses calls on the other. */
static void test_two_scenes(void **state)
{
	sg_scene *s = *state, *o = sgt_scene_new();
	sg_node a, b;
	uint64_t v;
	OK(sg_node_create(s, &a));
	OK(sg_node_create(o, &b));
	OK(sg_node_set_user(s, a, 1));
	OK(sg_node_set_user(o, b, 2));
	OK(sg_node_get_user(s, a, &v));
	assert_int_equal(v, 1);
	OK(sg_node_get_user(o, b, &v));
	assert_int_equal(v, 2);
	OK(sg_txn_begin(s));
	EXPECT(SG_ESTATE, sg_node_set_user(o, b, 3));
	EXPECT(SG_ESTATE, sg_node_get_user(o, b, &v));
	EXPECT(SG_ESTATE, sg_txn_begin(o));
	EXPECT(SG_ESTATE, sg_txn_commit(o));
	OK(sg_txn_commit(s));
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_read_begin(o));
	EXPECT(SG_ESTATE, sg_read_end(o));
	EXPECT(SG_ESTATE, sg_node_get_user(o, b, &v));
	OK(sg_read_end(s));
	OK(sg_node_destroy(s, a));
	OK(sg_node_destroy(o, b));
	sgt_scene_empty_and_free(o);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_config_default),
		cmocka_unit_test(test_create_destroy),
		cmocka_unit_test(test_create_bad_config),
		cmocka_unit_test(test_backend_caps),
		cmocka_unit_test(test_destroy_refusals),
		cmocka_unit_test(test_backend_name),
		cmocka_unit_test_setup_teardown(test_quiesce, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_stats, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_stats_no_wait, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test(test_pool_full),
		cmocka_unit_test(test_pool_growth),
		cmocka_unit_test_setup_teardown(test_stale_after_reuse, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_made_up_handles, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_stale_every_call, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test(test_strerror),
		cmocka_unit_test_setup_teardown(test_errmsg, sgt_setup_scene, sgt_teardown_scene),
		cmocka_unit_test_setup_teardown(test_two_scenes, sgt_setup_scene, sgt_teardown_scene),
	};
	return cmocka_run_group_tests_name("scene", tests, NULL, NULL);
}
