/*
 * test_locks.c — node locks (sg/node.h, paper 4.4): recursive for the
 * owner, SG_EBUSY for trylock from another thread and for another thread's
 * writer call inside its transaction, SG_ESTATE for unlock by a non-owner,
 * SG_EBUSY for destroy by the holder; other threads' writer calls wait
 * until the unlock; readers are never blocked.
 */
#include "sgt.h"

/* A helper thread runs one call and reports when it returned. */
enum op { OTHER_TRYLOCK, OTHER_LOCK, OTHER_UNLOCK, OTHER_SET_NAME, OTHER_SET_USER, OTHER_DESTROY, OTHER_ADD_CHILD, OTHER_ADD_PRIM,
          OTHER_PRIM_DESTROY, OTHER_GET_USER, OTHER_TXN_SET_USER };

struct call {
	sg_scene *s;
	enum op op;
	sg_node n, other;
	sg_prim p;
	_Atomic int done;
	int st, st2;
	uint64_t value;
	pthread_t th;
};

static void *run_call(void *arg)
{
	struct call *c = arg;
	switch (c->op) {
	case OTHER_TRYLOCK: c->st = sg_node_trylock(c->s, c->n); break;
	case OTHER_LOCK:
		c->st = sg_node_lock(c->s, c->n);
		if (c->st == SG_OK || c->st == SG_EOWNERDEAD) /* both grant the lock */
			c->st2 = sg_node_unlock(c->s, c->n);
		break;
	case OTHER_UNLOCK: c->st = sg_node_unlock(c->s, c->n); break;
	case OTHER_SET_NAME: c->st = sg_node_set_name(c->s, c->n, "from B"); break;
	case OTHER_SET_USER: c->st = sg_node_set_user(c->s, c->n, c->value); break;
	case OTHER_DESTROY: c->st = sg_node_destroy(c->s, c->n); break;
	case OTHER_ADD_CHILD: c->st = sg_node_add_child(c->s, c->other, c->n); break;
	case OTHER_ADD_PRIM: c->st = sg_node_add_prim(c->s, c->n, c->p); break;
	case OTHER_PRIM_DESTROY: c->st = sg_prim_destroy(c->s, c->p); break;
	case OTHER_GET_USER: c->st = sg_node_get_user(c->s, c->n, &c->value); break;
	case OTHER_TXN_SET_USER:
		/* Inside a transaction: no waiting (it could deadlock), SG_EBUSY,
		 * and the transaction stays open for its other edits. */
		c->st2 = sg_txn_begin(c->s);
		c->st = sg_node_set_user(c->s, c->n, 5);
		if (sg_node_set_user(c->s, c->other, 6) != SG_OK)
			c->st2 = -1;
		if (sg_txn_commit(c->s) != SG_OK)
			c->st2 = -2;
		break;
	}
	atomic_store(&c->done, 1);
	return NULL;
}

static void start(struct call *c) { assert_int_equal(pthread_create(&c->th, NULL, run_call, c), 0); }
static int finish(struct call *c)
{
	pthread_join(c->th, NULL);
	return c->st;
}
/* Runs a call on another thread to completion. */
static int elsewhere(sg_scene *s, enum op op, sg_node n)
{
	struct call c = {.s = s, .op = op, .n = n};
	start(&c);
	return finish(&c);
}

/* A thread that holds a node's lock until told to let go. */
struct holder {
	sg_scene *s;
	sg_node n;
	_Atomic int held, release;
	int st_lock, st_unlock;
	pthread_t th;
};

static void *holder_thread(void *arg)
{
	struct holder *h = arg;
	h->st_lock = sg_node_lock(h->s, h->n);
	atomic_store(&h->held, 1);
	while (!atomic_load(&h->release))
		sgt_sleep_ms(1);
	h->st_unlock = sg_node_unlock(h->s, h->n);
	return NULL;
}

static void hold(struct holder *h)
{
	assert_int_equal(pthread_create(&h->th, NULL, holder_thread, h), 0);
	while (!atomic_load(&h->held))
		sgt_sleep_ms(1);
	OK(h->st_lock);
}

static void release(struct holder *h)
{
	atomic_store(&h->release, 1);
	pthread_join(h->th, NULL);
	OK(h->st_unlock);
}

static void test_recursive(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	OK(sg_node_create(s, &n));
	OK(sg_node_lock(s, n));
	OK(sg_node_lock(s, n));
	OK(sg_node_trylock(s, n)); /* the owner's trylock nests too */
	OK(sg_node_set_user(s, n, 1)); /* the owner writes freely */
	OK(sg_node_unlock(s, n));
	OK(sg_node_unlock(s, n));
	EXPECT(SG_EBUSY, elsewhere(s, OTHER_TRYLOCK, n)); /* depth 1: still held (EBUSY: takes nothing) */
	OK(sg_node_unlock(s, n));
	EXPECT(SG_ESTATE, sg_node_unlock(s, n));
	assert_non_null(strstr(sg_errmsg(), "does not hold"));
	/* Free now: another thread takes it and gives it back. */
	OK(elsewhere(s, OTHER_LOCK, n));
	/* Held by a live thread: not ours to take or to give back. */
	{
		struct holder h = {.s = s, .n = n};
		hold(&h);
		EXPECT(SG_EBUSY, sg_node_trylock(s, n));
		EXPECT(SG_ESTATE, sg_node_unlock(s, n));
		EXPECT(SG_ESTATE, elsewhere(s, OTHER_UNLOCK, n)); /* nor a third thread's */
		EXPECT(SG_EBUSY, elsewhere(s, OTHER_TRYLOCK, n));
		release(&h);
	}
	OK(sg_node_trylock(s, n));
	OK(sg_node_unlock(s, n));
	OK(sg_node_destroy(s, n));
}

static void test_errors(void **state)
{
	sg_scene *s = *state;
	sg_node n, dead;
	OK(sg_node_create(s, &n));
	OK(sg_node_create(s, &dead));
	OK(sg_node_destroy(s, dead));
	EXPECT(SG_EINVAL, sg_node_lock(NULL, n));
	EXPECT(SG_EINVAL, sg_node_trylock(NULL, n));
	EXPECT(SG_EINVAL, sg_node_unlock(NULL, n));
	EXPECT(SG_ESTALE, sg_node_lock(s, SG_NULL_NODE));
	EXPECT(SG_ESTALE, sg_node_trylock(s, SG_NULL_NODE));
	EXPECT(SG_ESTALE, sg_node_unlock(s, SG_NULL_NODE));
	EXPECT(SG_ESTALE, sg_node_lock(s, dead));
	EXPECT(SG_ESTALE, sg_node_trylock(s, dead));
	EXPECT(SG_ESTALE, sg_node_unlock(s, dead));
	EXPECT(SG_ESTATE, sg_node_unlock(s, n)); /* nobody holds it */
	OK(sg_node_destroy(s, n));
}

/* The holder cannot destroy the node (SG_EBUSY, nothing changes) until it
 * has fully unlocked it. */
static void test_destroy_while_held(void **state)
{
	sg_scene *s = *state;
	sg_node p, n;
	size_t c;
	OK(sg_node_create(s, &p));
	OK(sg_node_create(s, &n));
	OK(sg_node_add_child(s, p, n));
	OK(sg_node_lock(s, n));
	OK(sg_node_lock(s, n));
	EXPECT(SG_EBUSY, sg_node_destroy(s, n));
	assert_non_null(strstr(sg_errmsg(), "lock"));
	OK(sg_node_unlock(s, n));
	EXPECT(SG_EBUSY, sg_node_destroy(s, n));
	OK(sg_txn_begin(s));
	EXPECT(SG_EBUSY, sg_node_destroy(s, n));
	OK(sg_txn_commit(s));
	OK(sg_node_get_children(s, p, NULL, 0, &c));
	assert_int_equal(c, 1);
	OK(sg_node_unlock(s, n));
	OK(sg_node_destroy(s, n));
	OK(sg_node_destroy(s, p));
}

/* Other threads' writer calls on a locked node wait until the unlock;
 * the owner keeps writing meanwhile; readers are not blocked. */
static void test_writers_wait(void **state)
{
	sg_scene *s = *state;
	sg_node n, parent, spare;
	sg_prim p;
	struct call c[6];
	char name[SG_NAME_MAX];
	uint64_t v;
	int i;
	OK(sg_node_create(s, &n));
	OK(sg_node_create(s, &parent));
	OK(sg_node_create(s, &spare));
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_node_lock(s, n));
	memset(c, 0, sizeof c);
	for (i = 0; i < 6; i++) {
		c[i].s = s;
		c[i].n = n;
		c[i].other = parent;
		c[i].p = p;
	}
	c[0].op = OTHER_SET_NAME;
	c[1].op = OTHER_SET_USER;
	c[1].value = 9;
	c[2].op = OTHER_ADD_CHILD;  /* n as the child */
	c[3].op = OTHER_ADD_PRIM;
	c[4].op = OTHER_LOCK;       /* lock, then unlock */
	c[5].op = OTHER_GET_USER;   /* a reader: not blocked */
	for (i = 0; i < 6; i++)
		start(&c[i]);
	OK(finish(&c[5]));
	sgt_sleep_ms(200);
	for (i = 0; i < 5; i++)
		assert_int_equal(atomic_load(&c[i].done), 0);
	/* Meanwhile the owner writes, and other nodes are writable by all. */
	OK(sg_node_set_user(s, n, 1));
	OK(sg_node_set_name(s, n, "owner"));
	OK(sg_node_get_user(s, n, &v));
	assert_int_equal(v, 1);
	OK(elsewhere(s, OTHER_SET_NAME, spare));
	OK(sg_node_unlock(s, n));
	for (i = 0; i < 5; i++)
		OK(finish(&c[i]));
	OK(c[4].st2);
	OK(sg_node_get_name(s, n, name, sizeof name));
	assert_string_equal(name, "from B");
	OK(sg_node_get_user(s, n, &v));
	assert_int_equal(v, 9);
	{
		size_t cnt;
		OK(sg_node_get_parents(s, n, NULL, 0, &cnt));
		assert_int_equal(cnt, 1);
		OK(sg_node_get_prims(s, n, NULL, 0, &cnt));
		assert_int_equal(cnt, 1);
	}
	/* Destroy from another thread waits too; so does destroying a prim
	 * that a locked node holds (it edits the node). */
	OK(sg_node_lock(s, n));
	{
		struct call d = {.s = s, .op = OTHER_DESTROY, .n = n}, pd = {.s = s, .op = OTHER_PRIM_DESTROY, .p = p};
		start(&d);
		start(&pd);
		sgt_sleep_ms(150);
		assert_int_equal(atomic_load(&d.done), 0);
		assert_int_equal(atomic_load(&pd.done), 0);
		OK(sg_node_unlock(s, n));
		OK(finish(&pd));
		OK(finish(&d));
	}
	EXPECT(SG_ESTALE, sg_node_get_user(s, n, &v));
	OK(sg_node_destroy(s, parent));
	OK(sg_node_destroy(s, spare));
}

/* Destroying a node edits its parents' and children's versions (their
 * lists lose it), as add_child and prim_destroy edit theirs: so it waits
 * for a lock on any of them, like those calls do.  The holder sees its
 * node's children change only when it lets go. */
static void test_neighbour_destroy_waits(void **state)
{
	sg_scene *s = *state;
	sg_node parent, n, child;
	size_t c;
	OK(sg_node_create(s, &parent));
	OK(sg_node_create(s, &n));
	OK(sg_node_create(s, &child));
	OK(sg_node_add_child(s, parent, n));
	OK(sg_node_add_child(s, n, child));
	/* The parent is locked: destroying its child waits. */
	OK(sg_node_lock(s, parent));
	{
		struct call d = {.s = s, .op = OTHER_DESTROY, .n = n};
		start(&d);
		sgt_sleep_ms(150);
		assert_int_equal(atomic_load(&d.done), 0);
		OK(sg_node_get_children(s, parent, NULL, 0, &c));
		assert_int_equal(c, 1);
		OK(sg_node_unlock(s, parent));
		OK(finish(&d));
	}
	OK(sg_node_get_children(s, parent, NULL, 0, &c));
	assert_int_equal(c, 0);
	/* The child is locked: destroying its parent waits. */
	OK(sg_node_add_child(s, parent, child));
	OK(sg_node_lock(s, child));
	{
		struct call d = {.s = s, .op = OTHER_DESTROY, .n = parent};
		start(&d);
		sgt_sleep_ms(150);
		assert_int_equal(atomic_load(&d.done), 0);
		OK(sg_node_get_parents(s, child, NULL, 0, &c));
		assert_int_equal(c, 1);
		OK(sg_node_unlock(s, child));
		OK(finish(&d));
	}
	OK(sg_node_get_parents(s, child, NULL, 0, &c));
	assert_int_equal(c, 0);
	/* Inside a transaction: SG_EBUSY, nothing changed. */
	OK(sg_node_create(s, &parent));
	OK(sg_node_add_child(s, parent, child));
	{
		struct holder h = {.s = s, .n = child};
		hold(&h);
		OK(sg_txn_begin(s));
		EXPECT(SG_EBUSY, sg_node_destroy(s, parent));
		OK(sg_txn_commit(s));
		release(&h);
	}
	OK(sg_node_get_parents(s, child, NULL, 0, &c));
	assert_int_equal(c, 1);
	OK(sg_node_destroy(s, parent));
	OK(sg_node_destroy(s, child));
}

/* Inside another thread's transaction the call does not wait: SG_EBUSY,
 * and that transaction goes on. */
static void test_busy_in_txn(void **state)
{
	sg_scene *s = *state;
	sg_node n, m;
	struct call c;
	uint64_t v;
	OK(sg_node_create(s, &n));
	OK(sg_node_create(s, &m));
	OK(sg_node_lock(s, n));
	memset(&c, 0, sizeof c);
	c.s = s;
	c.op = OTHER_TXN_SET_USER;
	c.n = n;
	c.other = m;
	start(&c);
	EXPECT(SG_EBUSY, finish(&c));
	OK(c.st2);
	OK(sg_node_get_user(s, n, &v));
	assert_int_equal(v, 0);
	OK(sg_node_get_user(s, m, &v));
	assert_int_equal(v, 6);
	OK(sg_node_unlock(s, n));
	OK(sg_node_destroy(s, n));
	OK(sg_node_destroy(s, m));
}

/* A lock taken inside a transaction outlives its commit and its abort. */
static void test_lock_in_txn(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	OK(sg_node_create(s, &n));
	OK(sg_txn_begin(s));
	OK(sg_node_lock(s, n));
	OK(sg_txn_abort(s));
	EXPECT(SG_EBUSY, elsewhere(s, OTHER_TRYLOCK, n));
	OK(sg_txn_begin(s));
	OK(sg_node_unlock(s, n));
	OK(sg_txn_commit(s));
	OK(elsewhere(s, OTHER_LOCK, n));
	OK(sg_node_destroy(s, n));
}

/* A thread that takes a node lock and a subtree lock and ends holding
 * them (optionally once told to). */
struct leaver {
	sg_scene *s;
	sg_node n, sub;
	_Atomic int held, go;
	int wait_for_go;
	int st1, st2;
	pthread_t th;
};

static void *leaver_thread(void *arg)
{
	struct leaver *l = arg;
	l->st1 = sg_node_lock(l->s, l->n);
	l->st2 = l->sub.id ? sg_subtree_lock(l->s, l->sub) : SG_OK;
	atomic_store(&l->held, 1);
	while (l->wait_for_go && !atomic_load(&l->go))
		sgt_sleep_ms(1);
	return NULL; /* ends holding both */
}

/* The owner's death has a defined outcome (sg/lock.h): its locks block
 * nobody, and the next thread to lock one gets it with SG_EOWNERDEAD.
 * Without it every lock call waited for ever (SG_EBUSY in the try form). */
static void test_owner_death(void **state)
{
	sg_scene *s = *state;
	sg_node n, r, kid;
	struct leaver l = {0};
	struct call c = {0};
	OK(sg_node_create(s, &n));
	OK(sg_node_create(s, &r));
	OK(sg_node_create(s, &kid));
	OK(sg_node_add_child(s, r, kid));
	l.s = s;
	l.n = n;
	l.sub = r;
	assert_int_equal(pthread_create(&l.th, NULL, leaver_thread, &l), 0);
	pthread_join(l.th, NULL);
	OK(l.st1);
	OK(l.st2);
	/* Writers go on inside the dead thread's subtree and on its node. */
	OK(sg_node_set_user(s, kid, 7));
	OK(sg_node_set_user(s, n, 8));
	/* The next locker learns it and holds the lock. */
	assert_int_equal(sg_node_trylock(s, n), SG_EOWNERDEAD);
	assert_non_null(strstr(sg_errmsg(), "ended"));
	assert_int_equal(elsewhere(s, OTHER_TRYLOCK, n), SG_EBUSY); /* it is ours now */
	OK(sg_node_lock(s, n));                                  /* recursive, as ours */
	OK(sg_node_unlock(s, n));
	OK(sg_node_unlock(s, n));
	assert_int_equal(elsewhere(s, OTHER_UNLOCK, n), SG_ESTATE);
	OK(sg_node_lock(s, n)); /* a plain lock again */
	OK(sg_node_unlock(s, n));
	assert_int_equal(sg_subtree_lock(s, r), SG_EOWNERDEAD);
	OK(sg_subtree_unlock(s, r));
	OK(sg_subtree_trylock(s, r));
	OK(sg_subtree_unlock(s, r));

	/* A locker already waiting when the owner's thread ends gets the lock
	 * (bounded: it looks again every 20 ms). */
	memset(&l, 0, sizeof l);
	l.s = s;
	l.n = n;
	l.wait_for_go = 1;
	assert_int_equal(pthread_create(&l.th, NULL, leaver_thread, &l), 0);
	while (!atomic_load(&l.held))
		sgt_sleep_ms(1);
	OK(l.st1);
	memset(&c, 0, sizeof c);
	c.s = s;
	c.op = OTHER_LOCK; /* locks (waiting), then unlocks */
	c.n = n;
	start(&c);
	sgt_sleep_ms(50);
	assert_false(atomic_load(&c.done)); /* waiting for the live owner */
	atomic_store(&l.go, 1);
	pthread_join(l.th, NULL);
	assert_int_equal(finish(&c), SG_EOWNERDEAD);
	OK(c.st2);
	OK(sg_node_trylock(s, n)); /* released by the waiter's unlock */
	OK(sg_node_unlock(s, n));
	OK(sg_node_destroy(s, kid));
	OK(sg_node_destroy(s, r));
	OK(sg_node_destroy(s, n));
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, sgt_setup_scene, sgt_teardown_scene)
	const struct CMUnitTest tests[] = {
		T(test_recursive),    T(test_errors),      T(test_destroy_while_held),
		T(test_writers_wait), T(test_neighbour_destroy_waits), T(test_busy_in_txn), T(test_lock_in_txn),
		T(test_owner_death),
	};
	return cmocka_run_group_tests_name("locks", tests, NULL, NULL);
}
