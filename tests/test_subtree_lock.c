/*
 * test_subtree_lock.c — subtree locks (sg/lock.h): what they exclude and
 * what they do not, conflicts between overlapping subtrees and node locks,
 * waiting, no hold-and-wait, cost independent of the subtree's size, and
 * many threads locking random overlapping subtrees without deadlock.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <time.h>

#include "internal.h"
#include "sgt_render.h"



/* A balanced tree of depth `depth` and fan-out `fan` below a new root. */
static sg_node tree(int depth, int fan, sg_node *all, int *n)
{
	sg_node r;
	int i;
	OK(sg_node_create(scene, &r));
	if (all)
		all[(*n)++] = r;
	if (depth > 0)
		for (i = 0; i < fan; i++)
			OK(sg_node_add_child(scene, r, tree(depth - 1, fan, all, n)));
	return r;
}

static sg_node child(sg_node n, int i)
{
	sg_node kids[16];
	size_t c;
	OK(sg_node_get_children(scene, n, kids, 16, &c));
	assert_true((size_t)i < c);
	return kids[i];
}

struct job { int kind; sg_node a, b; sg_prim p; sg_status st; double at; };
enum { J_EDIT, J_EDIT_TXN, J_ADD, J_REMOVE_TXN, J_TRYLOCK, J_NODE_TRYLOCK, J_PRIM_TXN, J_HOLD_THEN_EDIT };

static void *other(void *arg)
{
	struct job *j = arg;
	float t[3] = {1, 2, 3};
	switch (j->kind) {
	case J_EDIT:
		j->st = sg_node_set_translate(scene, j->a, t);
		break;
	case J_EDIT_TXN:
		sg_txn_begin(scene);
		j->st = sg_node_set_translate(scene, j->a, t);
		sg_txn_commit(scene);
		break;
	case J_ADD:
		sg_txn_begin(scene);
		j->st = sg_node_add_child(scene, j->a, j->b);
		sg_txn_abort(scene);
		break;
	case J_REMOVE_TXN:
		sg_txn_begin(scene);
		j->st = sg_node_remove_child(scene, j->a, j->b);
		sg_txn_abort(scene);
		break;
	case J_TRYLOCK:
		j->st = sg_subtree_trylock(scene, j->a);
		if (j->st == SG_OK)
			sg_subtree_unlock(scene, j->a);
		break;
	case J_NODE_TRYLOCK:
		j->st = sg_node_trylock(scene, j->a);
		if (j->st == SG_OK)
			sg_node_unlock(scene, j->a);
		break;
	case J_PRIM_TXN: {
		float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
		sg_txn_begin(scene);
		j->st = sg_prim_set_array(scene, j->p, SG_ATTR_POSITION, pos, 3, SG_COPY, NULL, NULL);
		sg_txn_abort(scene);
		break;
	}
	case J_HOLD_THEN_EDIT:
		/* Holding a lock of its own, it must not wait: SG_EBUSY at once. */
		sg_node_lock(scene, j->b);
		j->st = sg_node_set_translate(scene, j->a, t);
		sg_node_unlock(scene, j->b);
		break;
	}
	j->at = sgt_now();
	return NULL;
}

static sg_status run_other(int kind, sg_node a, sg_node b, sg_prim p)
{
	struct job j = {kind, a, b, p, SG_OK, 0};
	pthread_t th;
	assert_int_equal(pthread_create(&th, NULL, other, &j), 0);
	pthread_join(th, NULL);
	return j.st;
}

static void test_what_is_excluded(void **st)
{
	sg_node top, r, inside, outside, shared, loose;
	sg_prim prim;
	char buf[64];
	(void)st;
	OK(sg_scene_create(NULL, &scene));
	top = tree(3, 3, NULL, NULL);
	r = child(top, 0);
	inside = child(child(r, 1), 2);
	outside = child(child(top, 1), 0);
	/* A node with one parent inside r and one outside: inside both. */
	OK(sg_node_create(scene, &shared));
	OK(sg_node_add_child(scene, inside, shared));
	OK(sg_node_add_child(scene, outside, shared));
	prim = sgt_box_prim(scene, NULL);
	OK(sg_node_add_prim(scene, inside, prim));
	OK(sg_node_create(scene, &loose));

	OK(sg_subtree_lock(scene, r));
	assert_int_equal(run_other(J_EDIT_TXN, inside, SG_NULL_NODE, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_EDIT_TXN, r, SG_NULL_NODE, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_EDIT_TXN, shared, SG_NULL_NODE, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_EDIT_TXN, outside, SG_NULL_NODE, SG_NULL_PRIM), SG_OK);
	assert_int_equal(run_other(J_EDIT_TXN, top, SG_NULL_NODE, SG_NULL_PRIM), SG_OK); /* above r: not in it */
	assert_int_equal(run_other(J_PRIM_TXN, SG_NULL_NODE, SG_NULL_NODE, prim), SG_EBUSY);
	/* Moving into or out of the locked subtree changes it. */
	assert_int_equal(run_other(J_ADD, inside, loose, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_ADD, outside, loose, SG_NULL_PRIM), SG_OK);
	assert_int_equal(run_other(J_REMOVE_TXN, inside, shared, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_REMOVE_TXN, outside, shared, SG_NULL_PRIM), SG_EBUSY); /* shared is inside */
	/* Overlapping subtrees conflict, disjoint ones do not. */
	assert_int_equal(run_other(J_TRYLOCK, top, SG_NULL_NODE, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_TRYLOCK, inside, SG_NULL_NODE, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_TRYLOCK, child(top, 2), SG_NULL_NODE, SG_NULL_PRIM), SG_OK);
	assert_int_equal(run_other(J_NODE_TRYLOCK, inside, SG_NULL_NODE, SG_NULL_PRIM), SG_EBUSY);
	assert_int_equal(run_other(J_NODE_TRYLOCK, outside, SG_NULL_NODE, SG_NULL_PRIM), SG_OK);
	/* The owner goes on; the lock is recursive; readers read. */
	OK(sg_node_set_name(scene, inside, "mine"));
	OK(sg_subtree_lock(scene, r));
	OK(sg_subtree_unlock(scene, r));
	OK(sg_read_begin(scene));
	OK(sg_node_get_name(scene, inside, buf, sizeof buf));
	OK(sg_read_end(scene));
	assert_string_equal(buf, "mine");
	assert_int_equal(sg_node_destroy(scene, r), SG_EBUSY); /* holding its lock */
	OK(sg_subtree_unlock(scene, r));
	assert_int_equal(sg_subtree_unlock(scene, r), SG_ESTATE);
	assert_int_equal(run_other(J_EDIT_TXN, inside, SG_NULL_NODE, SG_NULL_PRIM), SG_OK);

	/* A node lock inside blocks a subtree lock over it, and the reverse. */
	OK(sg_node_lock(scene, inside));
	assert_int_equal(run_other(J_TRYLOCK, r, SG_NULL_NODE, SG_NULL_PRIM), SG_EBUSY);
	OK(sg_node_unlock(scene, inside));
	OK(sg_scene_destroy(scene));
}

struct waiter { sg_node n; double returned; sg_status st; };
static void *wait_edit(void *a)
{
	struct waiter *w = a;
	float t[3] = {5, 5, 5};
	w->st = sg_node_set_translate(scene, w->n, t);
	w->returned = sgt_now();
	return NULL;
}

static void test_waits_and_no_hold_and_wait(void **st)
{
	sg_node top, r, inside, mine;
	struct waiter w;
	pthread_t th;
	double unlocked;
	struct timespec ts = {0, 200000000};
	(void)st;
	OK(sg_scene_create(NULL, &scene));
	top = tree(2, 2, NULL, NULL);
	r = child(top, 0);
	inside = child(r, 1);
	mine = child(top, 1);
	OK(sg_subtree_lock(scene, r));
	w.n = inside;
	assert_int_equal(pthread_create(&th, NULL, wait_edit, &w), 0);
	nanosleep(&ts, NULL);
	unlocked = sgt_now();
	OK(sg_subtree_unlock(scene, r));
	pthread_join(th, NULL);
	OK(w.st);
	assert_true(w.returned >= unlocked); /* it waited for the unlock */
	/* A thread holding a lock of its own is told SG_EBUSY, not made to wait. */
	OK(sg_subtree_lock(scene, r));
	assert_int_equal(run_other(J_HOLD_THEN_EDIT, inside, mine, SG_NULL_PRIM), SG_EBUSY);
	OK(sg_subtree_unlock(scene, r));
	OK(sg_scene_destroy(scene));
}

static atomic_int hold_release, hold_ready;
static void *holder(void *a)
{
	sg_node n = *(sg_node *)a;
	if (sg_subtree_lock(scene, n) == SG_OK) {
		atomic_store(&hold_ready, 1);
		while (!atomic_load(&hold_release)) {
			struct timespec ts = {0, 1000000};
			nanosleep(&ts, NULL);
		}
		sg_subtree_unlock(scene, n);
	} else
		atomic_store(&hold_ready, -1);
	return NULL;
}

static void test_cost_is_not_the_subtree_size(void **st)
{
	sg_node top, big, small, third;
	uint64_t v0, big_cost, small_cost;
	pthread_t th;
	int n = 0;
	(void)st;
	OK(sg_scene_create(NULL, &scene));
	OK(sg_node_create(scene, &top));
	big = tree(6, 7, NULL, &n); /* 137,257 nodes */
	OK(sg_node_add_child(scene, top, big));
	small = tree(1, 2, NULL, &n);
	OK(sg_node_add_child(scene, top, small));
	third = tree(1, 2, NULL, &n);
	OK(sg_node_add_child(scene, top, third));
	/* Another thread holds a subtree lock elsewhere, so that every check
	 * really runs: the upward walk from the root being locked, and the walk
	 * up from the other thread's lock. */
	atomic_store(&hold_release, 0);
	atomic_store(&hold_ready, 0);
	assert_int_equal(pthread_create(&th, NULL, holder, &third), 0);
	while (!atomic_load(&hold_ready)) {
		struct timespec ts = {0, 1000000};
		nanosleep(&ts, NULL);
	}
	assert_int_equal(atomic_load(&hold_ready), 1);
	v0 = scene->lock_visits;
	OK(sg_subtree_lock(scene, big));
	big_cost = scene->lock_visits - v0;
	OK(sg_subtree_unlock(scene, big));
	v0 = scene->lock_visits;
	OK(sg_subtree_lock(scene, small));
	small_cost = scene->lock_visits - v0;
	OK(sg_subtree_unlock(scene, small));
	atomic_store(&hold_release, 1);
	pthread_join(th, NULL);
	printf("nodes visited locking a 137k-node subtree: %lu, a 3-node one: %lu\n", (unsigned long)big_cost,
	       (unsigned long)small_cost);
	/* Both are the ancestors of the two roots involved: a handful. */
	assert_true(big_cost > 0 && big_cost <= 8 && small_cost > 0 && small_cost <= 8);
	assert_int_equal(big_cost, small_cost);
	OK(sg_scene_destroy(scene));
}

/* Graph walks mark slots with a 32-bit stamp (sgi_w_stamp): across its
 * wrap, no slot's old mark may pass for a new walk's, or the walk would
 * skip that node and miss a cycle or a lock above it.  Every slot is left
 * holding the marks the next walks would take if nothing cleared them. */
static void test_stamp_wrap(void **st)
{
	sg_node a, b, c;
	struct sgi_pool *p;
	uint32_t i, n;
	int round;
	(void)st;
	OK(sg_scene_create(NULL, &scene));
	p = &scene->pools[SGI_K_NODE];
	OK(sg_node_create(scene, &a));
	OK(sg_node_create(scene, &b));
	OK(sg_node_create(scene, &c));
	OK(sg_node_add_child(scene, a, b));
	OK(sg_node_add_child(scene, b, c));
	for (round = 0; round < 3; round++) {
		scene->stamp = UINT32_MAX - (uint32_t)round;
		n = atomic_load_explicit(&p->nslots, memory_order_relaxed);
		for (i = 0; i < n; i++)
			sgi_pool_slot(p, i)->stamp = (uint32_t)(i % 3); /* 0 (unmarked), 1, 2 */
		for (i = 0; i < 3; i++)
			EXPECT(SG_ECYCLE, sg_node_add_child(scene, c, a));
		assert_true(scene->stamp != 0 && scene->stamp < 8);
	}
	/* The lock walk too: c lies in a's locked subtree, seen from here. */
	scene->stamp = UINT32_MAX;
	n = atomic_load_explicit(&p->nslots, memory_order_relaxed);
	for (i = 0; i < n; i++)
		sgi_pool_slot(p, i)->stamp = 1;
	OK(sg_subtree_lock(scene, a));
	OK(sg_node_lock(scene, c)); /* the caller's own subtree: granted */
	OK(sg_node_unlock(scene, c));
	OK(sg_subtree_unlock(scene, a));
	OK(sg_node_destroy(scene, c));
	OK(sg_node_destroy(scene, b));
	OK(sg_node_destroy(scene, a));
	OK(sg_scene_destroy(scene));
}

/* Many threads, random overlapping subtrees, seconds; while a thread holds
 * a subtree it stamps every node in it and checks that nobody else did. */
#define NT 6
static sg_node nodes[200];
static int nnodes;
static atomic_int violations, acquisitions, busy;

static int collect(sg_node n, sg_node *out, int cap, int k)
{
	sg_node kids[8];
	size_t c, i;
	if (k < cap)
		out[k++] = n;
	if (sg_node_get_children(scene, n, kids, 8, &c) == SG_OK)
		for (i = 0; i < c && i < 8; i++)
			k = collect(kids[i], out, cap, k);
	return k;
}

static void *locker(void *a)
{
	uint64_t token = (uint64_t)(intptr_t)a;
	unsigned seed = (unsigned)token * 7919u;
	double end = sgt_now() + 1.5 * (getenv("SG_STRESS_SCALE") ? atof(getenv("SG_STRESS_SCALE")) : 1.0);
	while (sgt_now() < end) {
		sg_node r = nodes[rand_r(&seed) % (unsigned)nnodes], sub[200];
		int k, i;
		if (sg_subtree_lock(scene, r) != SG_OK) {
			atomic_fetch_add(&violations, 1);
			continue;
		}
		atomic_fetch_add(&acquisitions, 1);
		k = collect(r, sub, 200, 0);
		for (i = 0; i < k; i++)
			if (sg_node_set_user(scene, sub[i], token) != SG_OK)
				atomic_fetch_add(&violations, 1);
		sched_yield();
		for (i = 0; i < k; i++) {
			uint64_t v = 0;
			sg_node_get_user(scene, sub[i], &v);
			if (v != token)
				atomic_fetch_add(&violations, 1); /* someone wrote inside our lock */
		}
		/* Outside our subtree, holding a lock: never a wait, perhaps a refusal. */
		{
			sg_status s = sg_node_set_user(scene, nodes[rand_r(&seed) % (unsigned)nnodes], 0);
			if (s == SG_EBUSY)
				atomic_fetch_add(&busy, 1);
			else if (s != SG_OK)
				atomic_fetch_add(&violations, 1);
		}
		/* Our own subtree changed by that last call?  Only if it lay inside. */
		if (sg_subtree_unlock(scene, r) != SG_OK)
			atomic_fetch_add(&violations, 1);
	}
	return NULL;
}

static void test_random_overlapping_no_deadlock(void **st)
{
	pthread_t th[NT];
	int i;
	(void)st;
	OK(sg_scene_create(NULL, &scene));
	nnodes = 0;
	tree(3, 4, nodes, &nnodes); /* 85 nodes */
	for (i = 0; i < NT; i++)
		assert_int_equal(pthread_create(&th[i], NULL, locker, (void *)(intptr_t)(i + 1)), 0);
	for (i = 0; i < NT; i++)
		pthread_join(th[i], NULL);
	printf("%d acquisitions, %d refusals while holding, %d violations\n", atomic_load(&acquisitions),
	       atomic_load(&busy), atomic_load(&violations));
	assert_int_equal(atomic_load(&violations), 0);
	assert_true(atomic_load(&acquisitions) > NT);
	OK(sg_scene_destroy(scene));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_what_is_excluded),
		cmocka_unit_test(test_waits_and_no_hold_and_wait),
		cmocka_unit_test(test_cost_is_not_the_subtree_size),
		cmocka_unit_test(test_stamp_wrap),
		cmocka_unit_test(test_random_overlapping_no_deadlock),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
