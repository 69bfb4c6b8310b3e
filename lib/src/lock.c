/*
 * lock.c — node locks and subtree locks (sg/node.h, sg/lock.h), the
 * checks every writer call makes against them, the waits for them, and
 * the liveness of their owners' threads.
 *
 * Invariants and why they hold:
 *
 *   - Every lock's state (a slot's lock record, internal.h: owners and
 *     depths; the scene's table of held locks) changes only under the
 *     scene's writer
 *     serialization, and every check reads it there.  So a lock granted is
 *     granted atomically with respect to every writer call, and a call that
 *     passed its checks cannot be overtaken by a lock on what it changes.
 *
 *   - A subtree lock on R covers every node with R among its ancestors-or-
 *     self, through every parent.  A writer call on node X therefore
 *     conflicts iff some ancestor-or-self of X is subtree-locked by another
 *     thread: one upward walk (visit stamps make a DAG's shared ancestors
 *     count once).  The walk is skipped while no subtree lock is held.
 *
 *   - Granting a subtree lock on R conflicts iff (a) an ancestor-or-self of
 *     R is subtree-locked by another thread, or (b) some lock of another
 *     thread — subtree or node — lies on a node with R among its ancestors-
 *     or-self.  (b) walks up from each held lock, not down from R, so the
 *     cost never grows with R's subtree.
 *
 *   - No deadlock: waiting (sgi_w_wait) happens only in an implicit
 *     transaction that holds nothing — no write lock across the wait, no
 *     node or subtree lock of its own — so no thread ever waits while
 *     holding something another waiter needs.
 *
 *   - A lock whose owner's thread has ended (its held entry's sgi_life is
 *     dead: a pthread key destructor clears it) is held by nobody: the
 *     conflict checks pass it over, so no writer waits on it, and the next
 *     thread to lock that very lock takes it over with SG_EOWNERDEAD, as a
 *     robust mutex's next locker does (sg/lock.h says why not release it).
 *     Waiters already asleep on it look again every 20 ms (sgi_w_wait):
 *     a thread's end broadcasts nothing.
 *
 *   - Waiters sleep on lock_cond under lock_mtx; an unlocker clears the
 *     owner under the write lock, then broadcasts under lock_mtx (see
 *     sgi_w_wait for why no wakeup is lost).  Owner fields are atomics only
 *     so that waiters can re-read them outside the write lock; relaxed
 *     order suffices, the mutexes order everything else.  A waiter reads
 *     them through a pointer taken under the write lock: records live as
 *     long as the pool (a slot made one at its first lock and keeps it),
 *     so the pointer stays good whatever happens to the node meanwhile.
 */
#include <stdlib.h>
#include <time.h>

#include "write.h"

/* ------------------------------------------------ owners' liveness */
static pthread_key_t life_key;
static pthread_once_t life_once = PTHREAD_ONCE_INIT;
static _Thread_local struct sgi_life *my_life;

/* The thread is ending: its locks' next lockers may take them. */
static void life_end(void *p)
{
	struct sgi_life *l = p;
	atomic_store_explicit(&l->alive, 0, memory_order_release);
	sgi_life_unref(l);
}

/* Without a key (the process ran out of them) no thread gets a life, and
 * locking answers SG_ENOMEM: a key never made must not be used, since an
 * unset pthread_key_t may name another library's key. */
static int life_key_ok;
static void life_init(void) { life_key_ok = pthread_key_create(&life_key, life_end) == 0; }

struct sgi_life *sgi_self_life(void)
{
	struct sgi_life *l;
	if (my_life)
		return my_life;
	pthread_once(&life_once, life_init);
	if (!life_key_ok || !(l = sgi_malloc(sizeof *l)))
		return NULL;
	atomic_init(&l->alive, 1);
	atomic_init(&l->refs, 1); /* the thread's own */
	if (pthread_setspecific(life_key, l) != 0) {
		sgi_free(l);
		return NULL;
	}
	return my_life = l;
}

void sgi_life_ref(struct sgi_life *l) { atomic_fetch_add_explicit(&l->refs, 1, memory_order_relaxed); }

void sgi_life_unref(struct sgi_life *l)
{
	/* acq_rel: the last one out sees every other's use before freeing. */
	if (l && atomic_fetch_sub_explicit(&l->refs, 1, memory_order_acq_rel) == 1)
		sgi_free(l);
}

/* ---------------------------------------------------------- the locks */
static struct sgi_slot *nslot(sg_scene *s, uint32_t idx) { return sgi_pool_slot(&s->pools[SGI_K_NODE], idx); }

/* A slot's lock record to read: an unlocked one if it never had its own.
 * Nothing writes through it (a depth changes only where the caller owns
 * the lock, and so the slot has its record). */
static struct sgi_slot_lock lk_none;
static struct sgi_slot_lock *lk_get(sg_scene *s, uint32_t idx)
{
	struct sgi_slot_lock *l = nslot(s, idx)->lk;
	return l ? l : &lk_none;
}

/* The record to lock with, made if the slot has none; NULL: out of memory. */
static struct sgi_slot_lock *lk_mut(sg_scene *s, uint32_t idx)
{
	struct sgi_slot *sl = nslot(s, idx);
	if (!sl->lk && (sl->lk = sgi_calloc(1, sizeof *sl->lk))) {
		atomic_init(&sl->lk->owner, 0);
		atomic_init(&sl->lk->sub_owner, 0);
	}
	return sl->lk;
}

int sgi_w_holds_lock(struct sgi_txn *tx, uint32_t idx)
{
	uint64_t me = sgi_self()->tid;
	struct sgi_slot_lock *l = lk_get(tx->s, idx);
	return atomic_load_explicit(&l->owner, memory_order_relaxed) == me ||
	       atomic_load_explicit(&l->sub_owner, memory_order_relaxed) == me;
}

static struct sgi_held *held_find(sg_scene *s, uint32_t idx, int subtree)
{
	uint32_t i;
	for (i = 0; i < s->nheld; i++)
		if (s->held[i].idx == idx && s->held[i].subtree == subtree)
			return &s->held[i];
	return NULL;
}

/* The lock's owner thread has ended (a lock held by nobody: see
 * sg/lock.h).  Only on a conflict path: held entries are few. */
static struct sgi_life *owner_life(sg_scene *s, uint32_t idx, int subtree)
{
	struct sgi_held *h = held_find(s, idx, subtree);
	return h ? h->life : NULL;
}

static int owner_dead(sg_scene *s, uint32_t idx, int subtree) { return sgi_life_dead(owner_life(s, idx, subtree)); }

/*
 * Walks the ancestors-or-self of `from` (writer view).  For each visited
 * node calls stop(arg, idx); stops and returns that node when it answers 1,
 * else returns SGI_NIL.  *nomem is set if the walk's stack could not grow.
 */
static uint32_t walk_up(struct sgi_txn *tx, uint32_t from, int (*stop)(struct sgi_txn *, uint32_t, void *), void *arg,
                        int *nomem)
{
	uint32_t local[64], *stack = local, n = 0, cap = 64, found = SGI_NIL;
	uint32_t stamp = sgi_w_stamp(tx->s);
	*nomem = 0;
	stack[n++] = from;
	nslot(tx->s, from)->stamp = stamp;
	while (n) {
		uint32_t i = stack[--n], k, c;
		const struct sgi_node_ver *v = SGI_CNODE(sgi_w_peek(tx, SGI_K_NODE, i));
		tx->s->lock_visits++;
		if (stop(tx, i, arg)) {
			found = i;
			break;
		}
		c = v ? sgi_ids_count(v->parents) : 0;
		for (k = 0; k < c; k++) {
			uint32_t p = sgi_ids_at(v->parents, k);
			struct sgi_slot *sl = nslot(tx->s, p);
			if (sl->stamp == stamp)
				continue;
			sl->stamp = stamp;
			if (n == cap) {
				uint32_t *ns = sgi_malloc(2 * cap * sizeof *ns);
				if (!ns) {
					*nomem = 1;
					goto out;
				}
				memcpy(ns, stack, n * sizeof *ns);
				if (stack != local)
					sgi_free(stack);
				stack = ns;
				cap *= 2;
			}
			stack[n++] = p;
		}
	}
out:
	if (stack != local)
		sgi_free(stack);
	return found;
}

static int sub_locked_by_other(struct sgi_txn *tx, uint32_t idx, void *me)
{
	uint64_t o = atomic_load_explicit(&lk_get(tx->s, idx)->sub_owner, memory_order_relaxed);
	return o && o != *(uint64_t *)me && !owner_dead(tx->s, idx, 1);
}

static int is_target(struct sgi_txn *tx, uint32_t idx, void *target)
{
	(void)tx;
	return idx == *(uint32_t *)target;
}

sg_status sgi_w_subcheck(struct sgi_txn *tx, uint32_t idx, const char *fn)
{
	uint64_t me = sgi_self()->tid;
	uint32_t at;
	int nomem;
	if (!tx->s->nsub)
		return SG_OK;
	at = walk_up(tx, idx, sub_locked_by_other, &me, &nomem);
	if (nomem)
		return sgi_err(SG_ENOMEM, "%s", fn);
	if (at == SGI_NIL)
		return SG_OK;
	{
		_Atomic uint64_t *f = &lk_get(tx->s, at)->sub_owner;
		return sgi_w_wait(tx, f, atomic_load_explicit(f, memory_order_relaxed), owner_life(tx->s, at, 1), fn,
		                 "subtree is locked");
	}
}

sg_status sgi_w_lockcheck(struct sgi_txn *tx, uint32_t idx, const char *fn)
{
	struct sgi_slot_lock *l = lk_get(tx->s, idx);
	uint64_t owner = atomic_load_explicit(&l->owner, memory_order_relaxed);
	if (owner && owner != sgi_self()->tid && !owner_dead(tx->s, idx, 0))
		return sgi_w_wait(tx, &l->owner, owner, owner_life(tx->s, idx, 0), fn, "node is locked");
	return sgi_w_subcheck(tx, idx, fn);
}

/* ------------------------------------------------------- the held table */
sg_status sgi_w_wait(struct sgi_txn *tx, _Atomic uint64_t *field, uint64_t value, struct sgi_life *owner,
                    const char *fn, const char *what)
{
	sg_scene *s = tx->s;
	if (!tx->implicit || tx->n)
		return sgi_err(SG_EBUSY, "%s: %s by another thread", fn, what);
	if (sgi_self()->locks_held)
		return sgi_err(SG_EBUSY, "%s: %s by another thread, and the caller holds a lock (waiting could deadlock)",
		              fn, what);
	/* Implicit and nothing touched yet: give the write lock back, wait for
	 * the owner's unlock, and have the caller start over.  lock_mtx is
	 * taken before the write lock is released, and the unlocker broadcasts
	 * under it after clearing the owner, so no wakeup is lost. */
	pthread_mutex_lock(&s->lock_mtx);
	if (owner) /* the entry may go while we wait: our own reference */
		sgi_life_ref(owner);
	sgi_w_close(tx);
	/* An owner whose thread ends never unlocks, and nothing broadcasts
	 * then: the wait wakes every 20 ms to look (above). */
	while (atomic_load_explicit(field, memory_order_relaxed) == value && !sgi_life_dead(owner)) {
		struct timespec ts;
		clock_gettime(CLOCK_REALTIME, &ts);
		ts.tv_nsec += 20000000;
		if (ts.tv_nsec >= 1000000000) {
			ts.tv_sec++;
			ts.tv_nsec -= 1000000000;
		}
		pthread_cond_timedwait(&s->lock_cond, &s->lock_mtx, &ts);
	}
	pthread_mutex_unlock(&s->lock_mtx);
	sgi_life_unref(owner);
	return SGI__RETRY;
}

static sg_status held_add(sg_scene *s, uint32_t idx, int subtree, uint64_t me, struct sgi_life *life)
{
	if (s->nheld == s->capheld) {
		uint32_t nc = s->capheld ? 2 * s->capheld : 16;
		struct sgi_held *nh = sgi_realloc(s->held, nc * sizeof *nh);
		if (!nh)
			return SG_ENOMEM;
		s->held = nh;
		s->capheld = nc;
	}
	s->held[s->nheld].idx = idx;
	s->held[s->nheld].subtree = (uint8_t)subtree;
	s->held[s->nheld].owner = me;
	s->held[s->nheld].life = life;
	sgi_life_ref(life);
	s->nheld++;
	s->nsub += (uint32_t)subtree;
	return SG_OK;
}

static void held_remove(sg_scene *s, uint32_t idx, int subtree)
{
	uint32_t i;
	for (i = 0; i < s->nheld; i++)
		if (s->held[i].idx == idx && s->held[i].subtree == subtree) {
			sgi_life_unref(s->held[i].life);
			s->held[i] = s->held[--s->nheld];
			s->nsub -= (uint32_t)subtree;
			return;
		}
}

static void broadcast(sg_scene *s)
{
	pthread_mutex_lock(&s->lock_mtx);
	pthread_cond_broadcast(&s->lock_cond);
	pthread_mutex_unlock(&s->lock_mtx);
}

/*
 * The lock at idx is held by a thread that has ended: the caller takes it
 * over as if it had just locked it, and learns so (SG_EOWNERDEAD).
 */
static sg_status take_over(sg_scene *s, uint32_t idx, int subtree, struct sgi_life *life, const char *fn)
{
	struct sgi_thread *t = sgi_self();
	struct sgi_slot_lock *l = lk_get(s, idx); /* its own: the lock is held */
	struct sgi_held *h = held_find(s, idx, subtree);
	sgi_life_unref(h->life);
	h->life = life;
	sgi_life_ref(life);
	h->owner = t->tid;
	atomic_store_explicit(subtree ? &l->sub_owner : &l->owner, t->tid, memory_order_relaxed);
	*(subtree ? &l->sub_depth : &l->depth) = 1;
	t->locks_held++;
	return sgi_err(SG_EOWNERDEAD, "%s: the %s lock's owner thread ended holding it; the caller holds it now", fn,
	              subtree ? "subtree" : "node");
}

/* ----------------------------------------------------------- node locks */
static sg_status do_node_lock(struct sgi_txn *tx, sg_node n, int try, const char *fn)
{
	struct sgi_thread *t = sgi_self();
	struct sgi_life *life;
	uint32_t idx;
	struct sgi_slot_lock *l;
	uint64_t owner;
	int dead;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, n.id, fn, &idx)))
		return st;
	l = lk_get(tx->s, idx);
	owner = atomic_load_explicit(&l->owner, memory_order_relaxed);
	if (owner == t->tid) {
		l->depth++;
		return SG_OK;
	}
	if (!(life = sgi_self_life()))
		return sgi_err(SG_ENOMEM, "%s", fn);
	dead = owner && owner_dead(tx->s, idx, 0);
	if (owner && !dead) {
		if (try)
			return sgi_err(SG_EBUSY, "%s: node is locked by another thread", fn);
		return sgi_w_wait(tx, &l->owner, owner, owner_life(tx->s, idx, 0), fn, "node is locked");
	}
	/* Inside another thread's locked subtree: that writer owns this node. */
	if (try && tx->s->nsub) {
		int nomem;
		if (walk_up(tx, idx, sub_locked_by_other, &t->tid, &nomem) != SGI_NIL || nomem)
			return sgi_err(nomem ? SG_ENOMEM : SG_EBUSY, "%s: node lies in a subtree locked by another thread", fn);
	} else if ((st = sgi_w_subcheck(tx, idx, fn)))
		return st;
	if (dead) /* checked as a free node would be; then it is the caller's */
		return take_over(tx->s, idx, 0, life, fn);
	if (!(l = lk_mut(tx->s, idx)) || (st = held_add(tx->s, idx, 0, t->tid, life)))
		return sgi_err(SG_ENOMEM, "%s", fn);
	atomic_store_explicit(&l->owner, t->tid, memory_order_relaxed);
	l->depth = 1;
	t->locks_held++;
	return SG_OK;
}

sg_status sg_node_lock(sg_scene *s, sg_node n) { SGI_WRITER(s, do_node_lock(tx, n, 0, "sg_node_lock")); }
sg_status sg_node_trylock(sg_scene *s, sg_node n) { SGI_WRITER(s, do_node_lock(tx, n, 1, "sg_node_trylock")); }

static sg_status do_unlock(struct sgi_txn *tx, sg_node n, int subtree, int *released, const char *fn)
{
	struct sgi_thread *t = sgi_self();
	uint32_t idx;
	struct sgi_slot_lock *l;
	_Atomic uint64_t *owner;
	uint32_t *depth;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, n.id, fn, &idx)))
		return st;
	l = lk_get(tx->s, idx);
	owner = subtree ? &l->sub_owner : &l->owner;
	depth = subtree ? &l->sub_depth : &l->depth;
	if (atomic_load_explicit(owner, memory_order_relaxed) != t->tid)
		return sgi_err(SG_ESTATE, "%s: the calling thread does not hold the lock", fn);
	if (--*depth == 0) {
		atomic_store_explicit(owner, 0, memory_order_relaxed);
		held_remove(tx->s, idx, subtree);
		t->locks_held--;
		*released = 1;
	}
	return SG_OK;
}

static sg_status unlock_call(sg_scene *s, sg_node n, int subtree, int *released, const char *fn)
{
	SGI_WRITER(s, do_unlock(tx, n, subtree, released, fn));
}

static sg_status unlock(sg_scene *s, sg_node n, int subtree, const char *fn)
{
	int released = 0;
	sg_status st = unlock_call(s, n, subtree, &released, fn);
	if (released)
		broadcast(s);
	return st;
}

sg_status sg_node_unlock(sg_scene *s, sg_node n) { return unlock(s, n, 0, "sg_node_unlock"); }

/* -------------------------------------------------------- subtree locks */
static sg_status do_subtree_lock(struct sgi_txn *tx, sg_node n, int try, const char *fn)
{
	struct sgi_thread *t = sgi_self();
	struct sgi_life *life;
	sg_scene *s = tx->s;
	uint32_t idx, i, at;
	struct sgi_slot_lock *l;
	uint64_t owner;
	int nomem;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_NODE, n.id, fn, &idx)))
		return st;
	l = lk_get(s, idx);
	owner = atomic_load_explicit(&l->sub_owner, memory_order_relaxed);
	if (owner == t->tid) {
		l->sub_depth++;
		return SG_OK;
	}
	if (!(life = sgi_self_life()))
		return sgi_err(SG_ENOMEM, "%s", fn);
	/* (a) an ancestor-or-self locked by another thread */
	at = s->nsub ? walk_up(tx, idx, sub_locked_by_other, &t->tid, &nomem) : SGI_NIL;
	if (s->nsub && nomem)
		return sgi_err(SG_ENOMEM, "%s", fn);
	if (at != SGI_NIL) {
		_Atomic uint64_t *f = &lk_get(s, at)->sub_owner;
		if (try)
			return sgi_err(SG_EBUSY, "%s: an enclosing subtree is locked by another thread", fn);
		return sgi_w_wait(tx, f, atomic_load_explicit(f, memory_order_relaxed), owner_life(s, at, 1), fn,
		                 "an enclosing subtree is locked");
	}
	/* (b) another thread's lock inside the subtree: walk up from each. */
	for (i = 0; i < s->nheld; i++) {
		const struct sgi_held *h = &s->held[i];
		if (h->owner == t->tid || sgi_life_dead(h->life))
			continue;
		if (walk_up(tx, h->idx, is_target, &idx, &nomem) != SGI_NIL || nomem) {
			struct sgi_slot_lock *hl = lk_get(s, h->idx);
			_Atomic uint64_t *f = h->subtree ? &hl->sub_owner : &hl->owner;
			if (nomem)
				return sgi_err(SG_ENOMEM, "%s", fn);
			if (try)
				return sgi_err(SG_EBUSY, "%s: a lock of another thread lies inside the subtree", fn);
			return sgi_w_wait(tx, f, h->owner, h->life, fn, "a node inside the subtree is locked");
		}
	}
	if (owner) /* (a) passed it over: its owner's thread has ended */
		return take_over(s, idx, 1, life, fn);
	if (!(l = lk_mut(s, idx)) || (st = held_add(s, idx, 1, t->tid, life)))
		return sgi_err(SG_ENOMEM, "%s", fn);
	atomic_store_explicit(&l->sub_owner, t->tid, memory_order_relaxed);
	l->sub_depth = 1;
	t->locks_held++;
	return SG_OK;
}

sg_status sg_subtree_lock(sg_scene *s, sg_node root) { SGI_WRITER(s, do_subtree_lock(tx, root, 0, "sg_subtree_lock")); }
sg_status sg_subtree_trylock(sg_scene *s, sg_node root)
{
	SGI_WRITER(s, do_subtree_lock(tx, root, 1, "sg_subtree_trylock"));
}
sg_status sg_subtree_unlock(sg_scene *s, sg_node root) { return unlock(s, root, 1, "sg_subtree_unlock"); }
