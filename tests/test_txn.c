/*
 * test_txn.c — sg/txn.h: transactions (begin/commit/abort, nesting, what
 * commit and abort make visible, failed calls inside), reader sections
 * (nesting, sg_read_seq, writer calls refused inside), and the writer
 * serialization a transaction holds.
 */
#include "sgt.h"

static void test_begin_commit_abort(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	uint64_t v;
	EXPECT(SG_EINVAL, sg_txn_begin(NULL));
	EXPECT(SG_EINVAL, sg_txn_commit(NULL));
	EXPECT(SG_EINVAL, sg_txn_abort(NULL));
	EXPECT(SG_ESTATE, sg_txn_commit(s));
	EXPECT(SG_ESTATE, sg_txn_abort(s));
	assert_false(sg_txn_active(s));
	assert_false(sg_txn_active(NULL));
	OK(sg_txn_begin(s));
	assert_true(sg_txn_active(s));
	EXPECT(SG_ESTATE, sg_txn_begin(s)); /* no nesting; the open one is intact */
	assert_non_null(strstr(sg_errmsg(), "nest"));
	assert_true(sg_txn_active(s));
	OK(sg_node_create(s, &n));
	OK(sg_node_set_user(s, n, 5));
	OK(sg_node_get_user(s, n, &v)); /* own uncommitted state */
	assert_int_equal(v, 5);
	OK(sg_txn_commit(s));
	assert_false(sg_txn_active(s));
	EXPECT(SG_ESTATE, sg_txn_commit(s));
	OK(sg_node_get_user(s, n, &v));
	assert_int_equal(v, 5);
	/* Empty transactions. */
	OK(sg_txn_begin(s));
	OK(sg_txn_commit(s));
	OK(sg_txn_begin(s));
	OK(sg_txn_abort(s));
	EXPECT(SG_ESTATE, sg_txn_abort(s));
	OK(sg_node_destroy(s, n));
}

/* Abort: nothing becomes visible, objects created inside are gone, objects
 * destroyed inside live on with their links, edits are undone. */
static void test_abort(void **state)
{
	sg_scene *s = *state;
	sg_node a, b, c, fresh, fresh2, all[3];
	sg_prim p, pfresh;
	sg_texture t, tfresh;
	uint32_t px = 0;
	float pos[3] = {1, 1, 1};
	sg_scene_stats st0, st1;
	struct sgt_buf d0 = {0}, d1 = {0};
	uint64_t v;
	OK(sg_node_create(s, &a));
	OK(sg_node_create(s, &b));
	OK(sg_node_create(s, &c));
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	OK(sg_node_add_child(s, a, b));
	OK(sg_node_add_child(s, b, c));
	OK(sg_node_add_prim(s, c, p));
	OK(sg_node_set_name(s, b, "b"));
	all[0] = a, all[1] = b, all[2] = c;
	sgt_digest(s, all, 3, &p, 1, &t, 1, &d0);
	OK(sg_scene_stats_get(s, &st0));

	OK(sg_txn_begin(s));
	OK(sg_node_create(s, &fresh));
	OK(sg_node_add_child(s, a, fresh));
	OK(sg_node_add_child(s, fresh, c));
	OK(sg_prim_create(s, SG_LINES, &pfresh));
	OK(sg_node_add_prim(s, fresh, pfresh));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &tfresh));
	OK(sg_prim_set_texture(s, p, tfresh));
	OK(sg_node_set_name(s, b, "renamed"));
	OK(sg_node_set_translate(s, c, pos));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, NULL, 0, SG_COPY, NULL, NULL));
	OK(sg_node_destroy(s, b)); /* destroyed inside: lives on after abort */
	OK(sg_prim_destroy(s, p));
	OK(sg_texture_destroy(s, t));
	OK(sg_node_create(s, &fresh2));
	OK(sg_node_destroy(s, fresh2));
	EXPECT(SG_ESTALE, sg_node_get_user(s, b, &v)); /* gone in our own view */
	OK(sg_txn_abort(s));

	sgt_digest(s, all, 3, &p, 1, &t, 1, &d1);
	assert_true(sgt_buf_eq(&d0, &d1));
	OK(sg_scene_stats_get(s, &st1));
	assert_int_equal(st1.nodes, st0.nodes);
	assert_int_equal(st1.prims, st0.prims);
	assert_int_equal(st1.textures, st0.textures);
	assert_int_equal(st1.commits, st0.commits);
	assert_int_equal(st1.seq, st0.seq);
	EXPECT(SG_ESTALE, sg_node_get_user(s, fresh, &v));
	EXPECT(SG_ESTALE, sg_node_set_user(s, fresh, 1));
	EXPECT(SG_ESTALE, sg_prim_get_key(s, pfresh, &v));
	EXPECT(SG_ESTALE, sg_texture_get_keys(s, tfresh, &v, &v));
	EXPECT(SG_ESTALE, sg_node_get_user(s, fresh2, &v));
	/* The survivors are fully usable. */
	OK(sg_node_set_user(s, b, 3));
	OK(sg_node_remove_child(s, b, c));
	OK(sg_node_remove_prim(s, c, p));
	{
		char why[256];
		if (!sgt_check_graph(s, all, 3, 0, why, sizeof why, NULL))
			fail_msg("%s", why);
	}
	free(d0.p);
	free(d1.p);
	OK(sg_node_destroy(s, a));
	OK(sg_node_destroy(s, b));
	OK(sg_node_destroy(s, c));
	OK(sg_prim_destroy(s, p));
	OK(sg_texture_destroy(s, t));
	OK(sg_scene_quiesce(s));
	OK(sg_scene_stats_get(s, &st1));
	assert_int_equal(st1.nodes + st1.prims + st1.textures, 0);
	assert_int_equal(st1.versions_live, 0);
}

/* A failed call inside a transaction changes nothing and leaves the
 * transaction open; commit publishes what succeeded. */
static void test_failed_call_inside(void **state)
{
	sg_scene *s = *state;
	sg_node a, b, all[2];
	struct sgt_buf d0 = {0}, d1 = {0};
	char name[SG_NAME_MAX];
	OK(sg_node_create(s, &a));
	OK(sg_node_create(s, &b));
	OK(sg_node_add_child(s, a, b));
	all[0] = a, all[1] = b;
	OK(sg_txn_begin(s));
	OK(sg_node_set_name(s, a, "a1"));
	sgt_digest(s, all, 2, NULL, 0, NULL, 0, &d0);
	EXPECT(SG_ECYCLE, sg_node_add_child(s, b, a));
	EXPECT(SG_EEXIST, sg_node_add_child(s, a, b));
	EXPECT(SG_EINVAL, sg_node_set_name(s, b, NULL));
	EXPECT(SG_ESTALE, sg_node_set_user(s, SG_NULL_NODE, 1));
	EXPECT(SG_ECYCLE, sg_node_merge(s, b, b));
	sgt_digest(s, all, 2, NULL, 0, NULL, 0, &d1);
	assert_true(sgt_buf_eq(&d0, &d1));
	assert_true(sg_txn_active(s));
	OK(sg_node_set_name(s, b, "b1"));
	OK(sg_txn_commit(s));
	OK(sg_node_get_name(s, a, name, sizeof name));
	assert_string_equal(name, "a1");
	OK(sg_node_get_name(s, b, name, sizeof name));
	assert_string_equal(name, "b1");
	free(d0.p);
	free(d1.p);
	OK(sg_node_destroy(s, a));
	OK(sg_node_destroy(s, b));
}

/* Created and destroyed in one transaction: nothing is left at commit. */
static void test_born_and_died(void **state)
{
	sg_scene *s = *state;
	sg_node a, n;
	sg_prim p;
	sg_scene_stats st0, st1;
	size_t c;
	OK(sg_node_create(s, &a));
	OK(sg_scene_stats_get(s, &st0));
	OK(sg_txn_begin(s));
	OK(sg_node_create(s, &n));
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_node_add_child(s, a, n));
	OK(sg_node_add_prim(s, n, p));
	OK(sg_node_destroy(s, n));
	OK(sg_prim_destroy(s, p));
	OK(sg_txn_commit(s));
	OK(sg_scene_stats_get(s, &st1));
	assert_int_equal(st1.nodes, st0.nodes);
	assert_int_equal(st1.prims, st0.prims);
	OK(sg_node_get_children(s, a, NULL, 0, &c));
	assert_int_equal(c, 0);
	OK(sg_node_destroy(s, a));
	OK(sg_scene_quiesce(s));
	OK(sg_scene_stats_get(s, &st1));
	assert_int_equal(st1.versions_live, 0);
}

static void test_reader_sections(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_scene_stats st;
	uint64_t seq;
	EXPECT(SG_EINVAL, sg_read_begin(NULL));
	EXPECT(SG_EINVAL, sg_read_end(NULL));
	EXPECT(SG_ESTATE, sg_read_end(s));
	assert_int_equal(sg_read_seq(NULL), 0);
	OK(sg_node_create(s, &n));
	OK(sg_scene_stats_get(s, &st));
	assert_int_equal(sg_read_seq(s), st.seq);
	OK(sg_read_begin(s));
	seq = sg_read_seq(s);
	assert_int_equal(seq, st.seq);
	OK(sg_read_begin(s)); /* nests */
	assert_int_equal(sg_read_seq(s), seq);
	OK(sg_read_end(s));
	EXPECT(SG_ESTATE, sg_node_set_user(s, n, 1)); /* still inside the outer one */
	OK(sg_read_end(s));
	EXPECT(SG_ESTATE, sg_read_end(s));
	OK(sg_node_set_user(s, n, 1));
	assert_true(sg_read_seq(s) > seq);
	/* Not inside a transaction. */
	OK(sg_txn_begin(s));
	EXPECT(SG_ESTATE, sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_read_end(s));
	OK(sg_txn_commit(s));
	OK(sg_node_destroy(s, n));
}

/* Every writer call of node.h and txn.h answers SG_ESTATE inside a reader
 * section and changes nothing. */
static void test_writers_refused_in_section(void **state)
{
	sg_scene *s = *state;
	sg_node a, b, x = {0x5};
	sg_prim p;
	float v3[3] = {1, 1, 1}, m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, q[4] = {0, 0, 0, 1};
	float lod[1] = {1};
	sg_node all[2];
	struct sgt_buf d0 = {0}, d1 = {0};
	sg_scene_stats st0, st1;
	OK(sg_node_create(s, &a));
	OK(sg_node_create(s, &b));
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_node_add_child(s, a, b));
	all[0] = a, all[1] = b;
	sgt_digest(s, all, 2, &p, 1, NULL, 0, &d0);
	OK(sg_scene_stats_get(s, &st0));
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_node_create(s, &x));
	EXPECT(SG_ESTATE, sg_node_destroy(s, b));
	EXPECT(SG_ESTATE, sg_node_add_child(s, b, a));
	EXPECT(SG_ESTATE, sg_node_remove_child(s, a, b));
	EXPECT(SG_ESTATE, sg_node_add_prim(s, a, p));
	EXPECT(SG_ESTATE, sg_node_remove_prim(s, a, p));
	EXPECT(SG_ESTATE, sg_node_merge(s, b, a));
	EXPECT(SG_ESTATE, sg_node_set_name(s, a, "x"));
	EXPECT(SG_ESTATE, sg_node_set_matrix(s, a, m));
	EXPECT(SG_ESTATE, sg_node_set_translate(s, a, v3));
	EXPECT(SG_ESTATE, sg_node_set_rotate(s, a, 1, v3));
	EXPECT(SG_ESTATE, sg_node_set_rotate_quat(s, a, q));
	EXPECT(SG_ESTATE, sg_node_set_scale(s, a, v3));
	EXPECT(SG_ESTATE, sg_node_set_mask(s, a, 0));
	EXPECT(SG_ESTATE, sg_node_set_switch(s, a, 0));
	EXPECT(SG_ESTATE, sg_node_set_lod(s, a, SG_LOD_DISTANCE, lod, 1));
	EXPECT(SG_ESTATE, sg_node_set_group(s, a));
	EXPECT(SG_ESTATE, sg_node_set_user(s, a, 1));
	EXPECT(SG_ESTATE, sg_node_lock(s, a));
	EXPECT(SG_ESTATE, sg_node_trylock(s, a));
	EXPECT(SG_ESTATE, sg_node_unlock(s, a));
	EXPECT(SG_ESTATE, sg_txn_begin(s));
	assert_non_null(strstr(sg_errmsg(), "reader section"));
	EXPECT(SG_ESTATE, sg_scene_quiesce(s));
	/* Getters work, on the section's snapshot. */
	{
		size_t c;
		OK(sg_node_get_children(s, a, NULL, 0, &c));
		assert_int_equal(c, 1);
	}
	OK(sg_read_end(s));
	assert_int_equal(x.id, 0x5);
	sgt_digest(s, all, 2, &p, 1, NULL, 0, &d1);
	assert_true(sgt_buf_eq(&d0, &d1));
	OK(sg_scene_stats_get(s, &st1));
	assert_int_equal(st1.commits, st0.commits);
	assert_int_equal(st1.nodes, st0.nodes);
	free(d0.p);
	free(d1.p);
	OK(sg_node_destroy(s, a));
	OK(sg_node_destroy(s, b));
	OK(sg_prim_destroy(s, p));
}

/* ------------------------------------------------ across threads */
struct atomic_ctx {
	sg_scene *s;
	sg_node n[8];
	_Atomic int stop;
	_Atomic long sections; /* read by the writer loop while the reader runs */
	long mixed;
};

static void *atomic_reader(void *arg)
{
	struct atomic_ctx *c = arg;
	while (!atomic_load(&c->stop)) {
		uint64_t v0 = 0, v;
		int i;
		TOK(sg_read_begin(c->s));
		for (i = 0; i < 8; i++) {
			TOK(sg_node_get_user(c->s, c->n[i], &v));
			if (i == 0)
				v0 = v;
			else if (v != v0)
				c->mixed++;
		}
		TOK(sg_read_end(c->s));
		atomic_fetch_add(&c->sections, 1);
	}
	return NULL;
}

/* Commit makes every change of the transaction visible at once: a reader
 * never sees some of the eight counters advanced and not the others. */
static void test_commit_atomic(void **state)
{
	sg_scene *s = *state;
	struct atomic_ctx c = {.s = s};
	pthread_t th;
	double end = sgt_now() + sgt_seconds(0.5);
	uint64_t round = 0;
	int i;
	atomic_store(&sgt_tfails, 0);
	for (i = 0; i < 8; i++)
		OK(sg_node_create(s, &c.n[i]));
	assert_int_equal(pthread_create(&th, NULL, atomic_reader, &c), 0);
	while (sgt_now() < end || c.sections < 10) {
		round++;
		OK(sg_txn_begin(s));
		for (i = 0; i < 8; i++)
			OK(sg_node_set_user(s, c.n[i], round));
		OK(sg_txn_commit(s));
		if (sgt_now() > end + 10)
			break;
	}
	atomic_store(&c.stop, 1);
	pthread_join(th, NULL);
	assert_no_thread_failures();
	print_message("%llu commits, %ld reader sections\n", (unsigned long long)round, atomic_load(&c.sections));
	assert_int_equal(c.mixed, 0);
	assert_true(c.sections >= 10);
	for (i = 0; i < 8; i++)
		OK(sg_node_destroy(s, c.n[i]));
}

struct wait_ctx {
	sg_scene *s;
	sg_node n;
	_Atomic int done;
	int st;
};

static void *writer_thread(void *arg)
{
	struct wait_ctx *w = arg;
	w->st = sg_node_set_user(w->s, w->n, 77);
	atomic_store(&w->done, 1);
	return NULL;
}

/* A transaction holds the writer serialization from begin to commit:
 * another thread's writer call returns only after the commit, and then
 * applies on top of it. */
static void test_txn_serializes_writers(void **state)
{
	sg_scene *s = *state;
	struct wait_ctx w = {.s = s};
	pthread_t th;
	uint64_t v;
	OK(sg_node_create(s, &w.n));
	OK(sg_txn_begin(s));
	OK(sg_node_set_user(s, w.n, 1));
	assert_int_equal(pthread_create(&th, NULL, writer_thread, &w), 0);
	sgt_sleep_ms(150);
	assert_int_equal(atomic_load(&w.done), 0);
	OK(sg_node_get_user(s, w.n, &v));
	assert_int_equal(v, 1);
	OK(sg_txn_commit(s));
	pthread_join(th, NULL);
	assert_int_equal(w.st, SG_OK);
	OK(sg_node_get_user(s, w.n, &v));
	assert_int_equal(v, 77);
	OK(sg_node_destroy(s, w.n));
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, sgt_setup_scene, sgt_teardown_scene)
	const struct CMUnitTest tests[] = {
		T(test_begin_commit_abort), T(test_abort),          T(test_failed_call_inside),
		T(test_born_and_died),      T(test_reader_sections), T(test_writers_refused_in_section),
		T(test_commit_atomic),      T(test_txn_serializes_writers),
	};
	return cmocka_run_group_tests_name("txn", tests, NULL, NULL);
}
