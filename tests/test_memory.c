/*
 * test_memory.c — reclamation keeps up: a writer edits transforms at full
 * rate while a reader loops reader sections back to back; sampled
 * versions_live and retired_pending must stay below a bound, and after
 * quiesce return to exactly one version per live object.
 *
 * Bound: 100000 versions (about 40 MB of node versions).  A reclaimer that
 * fell behind for good, or a grace period that never ended under a
 * reader that is never outside a section for long, would pass it within
 * the run.
 */
#include "sgt.h"

#define BOUND 100000u
#define NODES 16

struct memctx {
	sg_scene *s;
	sg_node n[NODES];
	sg_prim p;
	_Atomic int stop;
	long sections, commits;
};

static void *reader_main(void *arg)
{
	struct memctx *c = arg;
	while (!atomic_load(&c->stop)) {
		float m[16];
		int i;
		TOK(sg_read_begin(c->s));
		for (i = 0; i < NODES; i++)
			TOK(sg_node_get_local_matrix(c->s, c->n[i], m));
		TOK(sg_read_end(c->s));
		c->sections++;
	}
	return NULL;
}

static void *writer_main(void *arg)
{
	struct memctx *c = arg;
	uint64_t rng = 99;
	while (!atomic_load(&c->stop)) {
		float t[3] = {sgt_rand_float(&rng, -1, 1), 0, 0};
		TOK(sg_node_set_translate(c->s, c->n[sgt_rand_below(&rng, NODES)], t));
		c->commits++;
	}
	return NULL;
}

static void test_bounded_versions(void **state)
{
	struct memctx c;
	pthread_t rt, wt;
	sg_scene_stats st;
	uint64_t max_live = 0, max_pending = 0;
	long samples = 0;
	double end;
	float pos[3] = {0, 0, 0};
	int i;
	(void)state;
	atomic_store(&sgt_tfails, 0);
	memset(&c, 0, sizeof c);
	c.s = sgt_scene_new();
	OK(sg_prim_create(c.s, SG_POINTS, &c.p));
	OK(sg_prim_set_array(c.s, c.p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	for (i = 0; i < NODES; i++) {
		OK(sg_node_create(c.s, &c.n[i]));
		OK(sg_node_add_prim(c.s, c.n[i], c.p)); /* every move also updates the node above */
		if (i)
			OK(sg_node_add_child(c.s, c.n[0], c.n[i]));
	}
	assert_int_equal(pthread_create(&rt, NULL, reader_main, &c), 0);
	assert_int_equal(pthread_create(&wt, NULL, writer_main, &c), 0);
	end = sgt_now() + sgt_seconds(1.5);
	while (sgt_now() < end) {
		OK(sg_scene_stats_get(c.s, &st));
		if (st.versions_live > max_live)
			max_live = st.versions_live;
		if (st.retired_pending > max_pending)
			max_pending = st.retired_pending;
		samples++;
		if (st.versions_live >= BOUND || st.retired_pending >= BOUND)
			break;
		sgt_sleep_ms(5);
	}
	atomic_store(&c.stop, 1);
	pthread_join(wt, NULL);
	pthread_join(rt, NULL);
	assert_no_thread_failures();
	print_message("%s: %ld commits, %ld reader sections; max versions_live %llu, max retired_pending %llu "
	              "(%ld samples, bound %u)\n",
	              sg_backend_name(), c.commits, c.sections, (unsigned long long)max_live,
	              (unsigned long long)max_pending, samples, BOUND);
	assert_true(max_live < BOUND);
	assert_true(max_pending < BOUND);
	assert_true(c.commits > 100);
	assert_true(c.sections > 10);
	/* Back to one version per live object. */
	OK(sg_scene_quiesce(c.s));
	OK(sg_scene_stats_get(c.s, &st));
	assert_int_equal(st.retired_pending, 0);
	assert_int_equal(st.versions_live, NODES + 1);
	assert_int_equal(st.nodes + st.prims, NODES + 1);
	for (i = 0; i < NODES; i++)
		OK(sg_node_destroy(c.s, c.n[i]));
	OK(sg_prim_destroy(c.s, c.p));
	sgt_scene_empty_and_free(c.s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_bounded_versions),
	};
	return cmocka_run_group_tests_name("memory", tests, NULL, NULL);
}
