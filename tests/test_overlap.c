/*
 * test_overlap.c — what each backend promises about writers while a reader
 * section is open (sg/txn.h):
 *
 *   rcu:   writers never wait for readers.  A reader holds a section; a
 *          writer's calls return meanwhile (bounded by a timeout, so a
 *          backend that blocks fails instead of hanging); the reader's
 *          snapshot still shows the old state until it ends the section;
 *          what the writer retired waits for the section to end.
 *   mutex: writers wait until no reader section is open.  The writer's
 *          call returns only after the reader ends its section, and a
 *          waiting writer holds off new reader sections (writer
 *          preference).
 *
 * Each test skips itself, visibly, on the other backend.  Both also check
 * the same guarantee seen from a getter while another thread's
 * transaction is open.
 */
#include "sgt.h"

/* The non-blocking backends (rcu, epoch) make the promises the "rcu" tests
 * check; only the baseline makes writers wait for readers.  Each backend
 * says which in its backend.cmake (sgt.h). */
static int writers_overlap(void) { return sgt_writers_overlap_readers(); }

/* Waits up to `sec` seconds for *flag; returns whether it was set. */
static int wait_flag(_Atomic int *flag, double sec)
{
	double end = sgt_now() + sec;
	while (!atomic_load(flag)) {
		if (sgt_now() > end)
			return 0;
		sgt_sleep_ms(1);
	}
	return 1;
}

struct shared {
	sg_scene *s;
	sg_node n, doomed, born;
	sg_prim p;
	_Atomic int inside, writer_done, reader_done, reader_may_end;
	/* what the reader saw inside its section, after the writer's calls */
	int st_born, st_doomed;
	uint64_t user_before, user_after, doomed_user;
	float pos_after[3];
	int timed_out;
};

static void *holding_reader(void *arg)
{
	struct shared *c = arg;
	TOK(sg_read_begin(c->s));
	TOK(sg_node_get_user(c->s, c->n, &c->user_before));
	atomic_store(&c->inside, 1);
	/* Hold the section until the writer is done (rcu) or told to end
	 * (mutex), or for 5 s at most so that nothing hangs. */
	if (!wait_flag(&c->reader_may_end, 5.0))
		c->timed_out = 1;
	TOK(sg_node_get_user(c->s, c->n, &c->user_after));
	{
		uint64_t v;
		sg_node born = c->born;
		c->st_born = born.id ? (int)sg_node_get_user(c->s, born, &v) : -1;
		c->st_doomed = (int)sg_node_get_user(c->s, c->doomed, &c->doomed_user);
	}
	TOK(sg_prim_read_array(c->s, c->p, SG_ATTR_POSITION, 0, c->pos_after, 1));
	TOK(sg_read_end(c->s));
	atomic_store(&c->reader_done, 1);
	return NULL;
}

struct writes {
	struct shared *c;
	int st;
};

static void *writer(void *arg)
{
	struct writes *w = arg;
	struct shared *c = w->c;
	float pos[3] = {9, 9, 9};
	int i;
	w->st = sg_node_set_user(c->s, c->n, 2);
	for (i = 0; i < 100 && w->st == SG_OK; i++)
		w->st = sg_node_set_user(c->s, c->n, 2 + (uint64_t)i);
	if (w->st == SG_OK)
		w->st = sg_prim_set_array(c->s, c->p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL);
	if (w->st == SG_OK)
		w->st = sg_node_destroy(c->s, c->doomed);
	if (w->st == SG_OK)
		w->st = sg_node_create(c->s, &c->born);
	atomic_store(&c->writer_done, 1);
	return NULL;
}

static void setup_shared(struct shared *c)
{
	float pos[3] = {1, 1, 1};
	memset(c, 0, sizeof *c);
	c->s = sgt_scene_new();
	OK(sg_node_create(c->s, &c->n));
	OK(sg_node_create(c->s, &c->doomed));
	OK(sg_node_set_user(c->s, c->n, 1));
	OK(sg_node_set_user(c->s, c->doomed, 7));
	OK(sg_prim_create(c->s, SG_POINTS, &c->p));
	OK(sg_prim_set_array(c->s, c->p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
}

static void teardown_shared(struct shared *c)
{
	OK(sg_node_destroy(c->s, c->n));
	OK(sg_node_destroy(c->s, c->born));
	OK(sg_prim_destroy(c->s, c->p));
	sgt_scene_empty_and_free(c->s);
}

/* ------------------------------------------------------------- rcu */
static void test_rcu_writer_overlaps_reader(void **state)
{
	struct shared c;
	struct writes w;
	pthread_t rt, wt;
	sg_scene_stats st;
	uint64_t v;
	(void)state;
	if (!writers_overlap()) {
		print_message("skipped: the %s backend makes writers wait for readers by design "
		              "(test_mutex_writer_waits_for_reader checks that)\n",
		              sg_backend_name());
		skip();
	}
	atomic_store(&sgt_tfails, 0);
	setup_shared(&c);
	w.c = &c;
	assert_int_equal(pthread_create(&rt, NULL, holding_reader, &c), 0);
	assert_true(wait_flag(&c.inside, 5.0));
	assert_int_equal(pthread_create(&wt, NULL, writer, &w), 0);
	/* The writer's calls return while the reader is still inside. */
	if (!wait_flag(&c.writer_done, 5.0)) {
		atomic_store(&c.reader_may_end, 1);
		pthread_join(rt, NULL);
		pthread_join(wt, NULL);
		fail_msg("rcu: a writer call did not return within 5 s while a reader section was open");
	}
	assert_int_equal(atomic_load(&c.reader_done), 0);
	OK(w.st);
	/* Our own fresh getter sees the new state ... */
	OK(sg_node_get_user(c.s, c.n, &v));
	assert_int_equal(v, 101);
	EXPECT(SG_ESTALE, sg_node_get_user(c.s, c.doomed, &v));
	/* ... while what the writer retired waits for the open section. */
	sgt_sleep_ms(50);
	OK(sg_scene_stats_get(c.s, &st));
	assert_true(st.retired_pending > 0);
	assert_true(st.versions_live > 4);
	atomic_store(&c.reader_may_end, 1);
	pthread_join(rt, NULL);
	pthread_join(wt, NULL);
	assert_no_thread_failures();
	assert_false(c.timed_out);
	/* The reader's snapshot still showed the old state at its end. */
	assert_int_equal(c.user_before, 1);
	assert_int_equal(c.user_after, 1);
	assert_true(c.pos_after[0] == 1);
	assert_int_equal(c.st_doomed, SG_OK); /* destroyed after the snapshot: still there */
	assert_int_equal(c.doomed_user, 7);
	assert_int_equal(c.st_born, SG_ESTALE); /* created after the snapshot: not yet */
	/* Once the section ended, everything retired is reclaimed. */
	OK(sg_scene_quiesce(c.s));
	OK(sg_scene_stats_get(c.s, &st));
	assert_int_equal(st.retired_pending, 0);
	assert_int_equal(st.versions_live, 3);
	teardown_shared(&c);
}

/* ------------------------------------------------------------ mutex */
struct late_reader {
	sg_scene *s;
	_Atomic int entered;
	pthread_t th;
};

static void *late_reader_main(void *arg)
{
	struct late_reader *l = arg;
	TOK(sg_read_begin(l->s));
	atomic_store(&l->entered, 1);
	TOK(sg_read_end(l->s));
	return NULL;
}

static void test_mutex_writer_waits_for_reader(void **state)
{
	struct shared c;
	struct writes w;
	struct late_reader late;
	pthread_t rt, wt;
	uint64_t v;
	(void)state;
	if (writers_overlap()) {
		print_message("skipped: the %s backend lets writers run while readers read by design "
		              "(test_rcu_writer_overlaps_reader checks that)\n",
		              sg_backend_name());
		skip();
	}
	atomic_store(&sgt_tfails, 0);
	setup_shared(&c);
	w.c = &c;
	assert_int_equal(pthread_create(&rt, NULL, holding_reader, &c), 0);
	assert_true(wait_flag(&c.inside, 5.0));
	assert_int_equal(pthread_create(&wt, NULL, writer, &w), 0);
	/* The writer does not get through while the section is open ... */
	assert_false(wait_flag(&c.writer_done, 0.3));
	/* ... and, waiting, holds off a new reader section (writer preference). */
	memset(&late, 0, sizeof late);
	late.s = c.s;
	assert_int_equal(pthread_create(&late.th, NULL, late_reader_main, &late), 0);
	assert_false(wait_flag(&late.entered, 0.2));
	assert_int_equal(atomic_load(&c.writer_done), 0);
	/* The reader ends its section: the writer proceeds, then the late reader. */
	atomic_store(&c.reader_may_end, 1);
	pthread_join(rt, NULL);
	assert_true(wait_flag(&c.writer_done, 5.0));
	pthread_join(wt, NULL);
	pthread_join(late.th, NULL);
	assert_no_thread_failures();
	assert_false(c.timed_out);
	OK(w.st);
	/* The reader saw only the old state, of course. */
	assert_int_equal(c.user_before, 1);
	assert_int_equal(c.user_after, 1);
	assert_int_equal(c.st_doomed, SG_OK);
	assert_int_equal(c.st_born, -1); /* the writer had not created it yet */
	OK(sg_node_get_user(c.s, c.n, &v));
	assert_int_equal(v, 101);
	teardown_shared(&c);
}

/* ------------------------- a getter during another thread's transaction */
struct getter {
	sg_scene *s;
	sg_node n;
	uint64_t v;
	int st;
	_Atomic int done;
};

static void *getter_main(void *arg)
{
	struct getter *g = arg;
	g->st = sg_node_get_user(g->s, g->n, &g->v);
	atomic_store(&g->done, 1);
	return NULL;
}

/* rcu: answers at once, from the last commit.  mutex: waits for the commit
 * (the open transaction holds the lock exclusively), then sees it. */
static void test_getter_during_txn(void **state)
{
	sg_scene *s = sgt_scene_new();
	struct getter g;
	pthread_t th;
	int rcu = writers_overlap();
	(void)state;
	memset(&g, 0, sizeof g);
	g.s = s;
	OK(sg_node_create(s, &g.n));
	OK(sg_node_set_user(s, g.n, 1));
	OK(sg_txn_begin(s));
	OK(sg_node_set_user(s, g.n, 2));
	assert_int_equal(pthread_create(&th, NULL, getter_main, &g), 0);
	if (rcu) {
		int ok = wait_flag(&g.done, 5.0);
		OK(sg_txn_commit(s));
		pthread_join(th, NULL);
		assert_true(ok);
		OK(g.st);
		assert_int_equal(g.v, 1); /* uncommitted state is the writer's own */
	} else {
		assert_false(wait_flag(&g.done, 0.3));
		OK(sg_txn_commit(s));
		pthread_join(th, NULL);
		OK(g.st);
		assert_int_equal(g.v, 2);
	}
	OK(sg_node_destroy(s, g.n));
	sgt_scene_empty_and_free(s);
}

/*
 * No argument: all three tests (the other backend's skips itself).  "rcu",
 * "mutex": that policy's test alone, exit status 77 (skipped, for ctest)
 * on a backend that promises the other.  "common": the test both run.
 */
int main(int argc, char **argv)
{
	const struct CMUnitTest all[] = {
		cmocka_unit_test(test_rcu_writer_overlaps_reader),
		cmocka_unit_test(test_mutex_writer_waits_for_reader),
		cmocka_unit_test(test_getter_during_txn),
	};
	const struct CMUnitTest overlap[] = {cmocka_unit_test(test_rcu_writer_overlaps_reader)};
	const struct CMUnitTest wait[] = {cmocka_unit_test(test_mutex_writer_waits_for_reader)};
	const struct CMUnitTest common[] = {cmocka_unit_test(test_getter_during_txn)};
	const char *which = argc > 1 ? argv[1] : "";
	int rcu = !strcmp(which, "rcu");
	if (rcu || !strcmp(which, "mutex")) {
		if (rcu != writers_overlap()) {
			printf("SKIPPED: test_%s: the %s backend promises the opposite (test_overlap_%s checks it)\n",
			       rcu ? "rcu_writer_overlaps_reader" : "mutex_writer_waits_for_reader", sg_backend_name(),
			       rcu ? "mutex" : "rcu");
			return 77;
		}
		return rcu ? cmocka_run_group_tests_name("rcu", overlap, NULL, NULL)
		           : cmocka_run_group_tests_name("mutex", wait, NULL, NULL);
	}
	if (!strcmp(which, "common"))
		return cmocka_run_group_tests_name("overlap", common, NULL, NULL);
	return cmocka_run_group_tests_name("overlap", all, NULL, NULL);
}
