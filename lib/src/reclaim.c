/*
 * reclaim.c — deferred reclamation and frame pins, shared by every backend.
 *
 * What may be freed, and when.  A version V superseded by the commit with
 * number S is needed by exactly the readers whose snapshot is below S.
 * Those are of two kinds:
 *
 *   (a) reader sections (a view stage, a getter) that walk chains;
 *   (b) frames whose render stage still uses V after its view stage left
 *       its reader section (multistage-parallel, view-parallel).
 *
 * (a) is the backend's grace period: once sgi_sync_grace_period() returns
 * on this thread, every section that was open when the entry reached us
 * has ended, and any section opened later took a snapshot >= S (the
 * writer stored the commit number before handing the entry over).
 *
 * (b) is pins: a frame stores its snapshot in a pin slot from inside its
 * reader section, and clears it (store-release) after its last stage.
 * After the grace period every pin that holds a snapshot below S is
 * visible here: its store was made inside a section that the grace period
 * waited for (baseline: under the rwlock the writer later took).  So V may
 * be freed when every pin is >= S.  Pins are read with acquire, so a
 * render stage's last use of V happens before the free.
 *
 * A destroyed object's slot takes two steps, because readers find a slot's
 * head without a snapshot check: UNLINK (once no reader can want the old
 * state) stores NULL into the head, then after one more grace period SLOT
 * frees the tombstone and hands the slot back to the pool, and tells the
 * listeners (pipes) so that they drop their GL objects for it.
 *
 * Everything here runs on one reclaimer thread per scene, so writers never
 * wait for a grace period: a writer's commit only links its entries onto
 * the queue (a short mutex).
 *
 * Batching.  A grace period is dear for everyone, not only for us: liburcu's
 * memb flavour interrupts every CPU running the process (membarrier), and
 * waking this thread costs the writer a system call.  So a writer signals
 * only a reclaimer that sleeps, and the reclaimer, once woken, lets
 * commits gather for SGI_RECLAIM_BATCH_MS (or until SGI_RECLAIM_BATCH_MAX
 * entries wait, or someone quiesces) before one grace period covers them
 * all.  Versions then live at most that much longer than they must.
 *
 * The fork gate (fork_gate.c).  This thread runs on its own schedule from
 * sg_scene_create on, and frees at any moment, so it is the one thread a
 * model load's fork could catch inside the allocator.  It therefore holds
 * the gate's read side whenever it runs and lets go only to block: the
 * condition waits below and the grace period, none of which allocates.
 * Its first steps (the thread's start, its first touch of thread-local
 * storage) and its last (the thread's exit) are covered by the creating
 * and the joining thread, which hold the read side until the thread is
 * inside the gate, or gone.
 */
#include <errno.h>
#include <sched.h>
#include <stdlib.h>
#include <time.h>

#include "internal.h"

void sgi_params_unref(struct sgi_params *p);

uint64_t sgi_pins_min(sg_scene *s)
{
	uint64_t m = UINT64_MAX;
	int i;
	for (i = 0; i < SGI_MAX_PINS; i++) {
		/* Acquire: see the header comment, (b). */
		uint64_t p = atomic_load_explicit(&s->rc.pins[i], memory_order_acquire);
		if (p < m)
			m = p;
	}
	return m;
}

static void notify(sg_scene *s, struct sgi_retired *e)
{
	struct sgi_listener *l;
	pthread_mutex_lock(&s->rc.mtx);
	for (l = s->rc.listeners; l; l = l->next)
		l->fn(l->arg, e->kind, e->idx, e->gen);
	pthread_mutex_unlock(&s->rc.mtx);
}

/* Processes what the pins allow; returns entries freed, moves UNLINKed
 * slots onto *regp for one more grace period. */
static uint64_t process(sg_scene *s, struct sgi_retired **wait, struct sgi_retired **regp)
{
	uint64_t m = sgi_pins_min(s), done = 0;
	struct sgi_retired **pp = wait, *e;
	while ((e = *pp)) {
		if (e->seq > m) {
			pp = &e->next;
			continue;
		}
		*pp = e->next;
		switch (e->op) {
		case SGI_RT_VER:
			sgi_ver_free(e->ver);
			atomic_fetch_sub_explicit(&s->versions_live, 1, memory_order_relaxed);
			sgi_free(e);
			done++;
			break;
		case SGI_RT_UNLINK: {
			/* Relaxed is enough: readers that load NULL touch nothing, and
			 * those that still load the tombstone are covered by the next
			 * grace period. */
			atomic_store_explicit(sgi_pool_head(&s->pools[e->kind], e->idx), NULL, memory_order_relaxed);
			e->op = SGI_RT_SLOT;
			e->next = *regp;
			*regp = e;
			break;
		}
		case SGI_RT_SLOT:
			sgi_ver_free(e->ver);
			atomic_fetch_sub_explicit(&s->versions_live, 1, memory_order_relaxed);
			notify(s, e);
			sgi_pool_return(&s->pools[e->kind], e->idx);
			sgi_free(e);
			done++;
			break;
		}
	}
	return done;
}

static void append(struct sgi_retired **dst, struct sgi_retired *list)
{
	while (*dst)
		dst = &(*dst)->next;
	*dst = list;
}

#define SGI_RECLAIM_BATCH_MS 1
#define SGI_RECLAIM_BATCH_MAX 4096u

static void deadline_ms(struct timespec *ts, long ms)
{
	clock_gettime(CLOCK_REALTIME, ts);
	ts->tv_nsec += ms * 1000000;
	if (ts->tv_nsec >= 1000000000) {
		ts->tv_sec++;
		ts->tv_nsec -= 1000000000;
	}
}

/* Blocks outside the fork gate (see the header); ts NULL: no deadline.
 * The gate is taken again before m, never under it: every thread takes
 * the gate first, so there is one lock order.  (Re-entered under m, the
 * read side cannot deadlock either, as glibc's rwlock prefers readers,
 * but TSan's lock-order check does not know that, and reports it.)  The
 * callers test their conditions again after a wait, so m's release here
 * costs at most a wasted signal. */
static int wait_ungated(pthread_cond_t *c, pthread_mutex_t *m, const struct timespec *ts)
{
	int r;
	sgi_fork_gate_leave();
	r = ts ? pthread_cond_timedwait(c, m, ts) : pthread_cond_wait(c, m);
	pthread_mutex_unlock(m);
	sgi_fork_gate_enter();
	pthread_mutex_lock(m);
	return r;
}

/* Under rc->mtx: may the batch keep growing (see the header)? */
static int batching(const struct sgi_reclaim *rc)
{
	return rc->running && !rc->hurry && rc->retired - rc->processed < SGI_RECLAIM_BATCH_MAX;
}

static void *reclaimer(void *arg)
{
	sg_scene *s = arg;
	struct sgi_reclaim *rc = &s->rc;
	struct sgi_retired *wait = NULL, *regp = NULL;
	sgi_fork_gate_enter();
	pthread_mutex_lock(&rc->mtx);
	rc->started = 1;
	pthread_cond_broadcast(&rc->idle_cond);
	for (;;) {
		struct sgi_retired *fresh;
		uint64_t done;
		while (rc->running && !rc->queue && !wait && !regp) {
			rc->sleeping = 1;
			wait_ungated(&rc->cond, &rc->mtx, NULL);
			rc->sleeping = 0;
		}
		if (!rc->running && !rc->queue && !wait && !regp)
			break;
		if (rc->queue && batching(rc)) {
			/* Writers do not signal now unless the batch is full or
			 * someone quiesces. */
			struct timespec ts;
			deadline_ms(&ts, SGI_RECLAIM_BATCH_MS);
			while (batching(rc) && wait_ungated(&rc->cond, &rc->mtx, &ts) == 0)
				;
		}
		fresh = rc->queue;
		rc->queue = rc->queue_tail = NULL;
		pthread_mutex_unlock(&rc->mtx);

		append(&fresh, regp);
		regp = NULL;
		if (fresh) {
			sgi_fork_gate_leave();
			sgi_sync_grace_period(s->sync);
			sgi_fork_gate_enter();
			append(&wait, fresh);
		}
		done = process(s, &wait, &regp);

		pthread_mutex_lock(&rc->mtx);
		rc->processed += done;
		if (rc->processed == rc->retired)
			pthread_cond_broadcast(&rc->idle_cond);
		if (wait && !rc->queue && !regp) {
			/* Waiting on pins only: frames end within milliseconds, so
			 * poll rather than make every frame signal us. */
			struct timespec ts;
			deadline_ms(&ts, 1);
			wait_ungated(&rc->cond, &rc->mtx, &ts);
		}
	}
	pthread_mutex_unlock(&rc->mtx);
	sgi_fork_gate_leave();
	return NULL;
}

int sgi_reclaim_start(sg_scene *s)
{
	struct sgi_reclaim *rc = &s->rc;
	int i;
	for (i = 0; i < SGI_MAX_PINS; i++)
		atomic_init(&rc->pins[i], UINT64_MAX);
	if (pthread_mutex_init(&rc->mtx, NULL) != 0)
		return -1;
	if (pthread_cond_init(&rc->cond, NULL) != 0)
		goto fail_mtx;
	if (pthread_cond_init(&rc->idle_cond, NULL) != 0)
		goto fail_cond;
	rc->running = 1;
	rc->started = 0;
	/* The thread's start runs under our hold of the gate (see the header). */
	sgi_fork_gate_enter();
	if (pthread_create(&rc->thread, NULL, reclaimer, s) != 0) {
		sgi_fork_gate_leave();
		goto fail_idle;
	}
	pthread_mutex_lock(&rc->mtx);
	while (!rc->started)
		pthread_cond_wait(&rc->idle_cond, &rc->mtx);
	pthread_mutex_unlock(&rc->mtx);
	sgi_fork_gate_leave();
	return 0;
fail_idle:
	pthread_cond_destroy(&rc->idle_cond);
fail_cond:
	pthread_cond_destroy(&rc->cond);
fail_mtx:
	pthread_mutex_destroy(&rc->mtx);
	return -1;
}

void sgi_reclaim_stop(sg_scene *s)
{
	struct sgi_reclaim *rc = &s->rc;
	struct sgi_listener *l;
	pthread_mutex_lock(&rc->mtx);
	rc->running = 0;
	pthread_cond_broadcast(&rc->cond);
	pthread_mutex_unlock(&rc->mtx);
	/* The thread's exit runs under our hold of the gate (see the header). */
	sgi_fork_gate_enter();
	pthread_join(rc->thread, NULL);
	sgi_fork_gate_leave();
	while ((l = rc->listeners)) {
		rc->listeners = l->next;
		sgi_free(l);
	}
	pthread_cond_destroy(&rc->idle_cond);
	pthread_cond_destroy(&rc->cond);
	pthread_mutex_destroy(&rc->mtx);
}

#define SGI_RETIRE_HIGH 32768u
#define SGI_RETIRE_NAP_NS 50000L

void sgi_reclaim_hand(sg_scene *s, struct sgi_retired *list, uint64_t n)
{
	struct sgi_reclaim *rc = &s->rc;
	uint64_t backlog;
	if (!list)
		return;
	struct sgi_retired *tail = list;
	/* Find the batch's tail outside the mutex, then link in O(1): walking
	 * the whole queue on every commit made writers pay for a long frame's
	 * backlog (measured: 410k -> 138k commits/s behind 50 ms sections). */
	while (tail->next)
		tail = tail->next;
	pthread_mutex_lock(&rc->mtx);
	if (rc->queue)
		rc->queue_tail->next = list;
	else
		rc->queue = list;
	rc->queue_tail = tail;
	rc->retired += n;
	backlog = rc->retired - rc->processed;
	/* Signal a sleeping reclaimer, or a batching one whose batch is full;
	 * otherwise it is awake and will find the entries (see the header). */
	if (rc->sleeping || backlog >= SGI_RECLAIM_BATCH_MAX)
		pthread_cond_signal(&rc->cond);
	pthread_mutex_unlock(&rc->mtx);
	/* Backpressure without waiting: on a small machine a full-rate writer
	 * can starve the reclaimer of CPU, and memory then grows with every
	 * commit.  Past a high-water mark the writer offers the CPU once per
	 * commit; past twice that (the yield was not enough: CFS may hand the
	 * CPU straight back, as seen on a loaded 2-core machine, where 220k
	 * commits/s left 100k versions pending) it sleeps SGI_RETIRE_NAP_NS a
	 * commit, which gives the reclaimer real CPU time.  Either way it never
	 * waits for a grace period, a reader or a frame: the delay is fixed. */
	if (backlog > 2 * SGI_RETIRE_HIGH) {
		struct timespec nap = {0, SGI_RETIRE_NAP_NS};
		nanosleep(&nap, NULL);
	} else if (backlog > SGI_RETIRE_HIGH) {
		sched_yield();
	}
}

sg_status sg_scene_quiesce(sg_scene *s)
{
	struct sgi_thread *t = sgi_self();
	if (!s)
		return sgi_err(SG_EINVAL, "sg_scene_quiesce: scene is NULL");
	if (t->txn || t->rdepth)
		return sgi_err(SG_ESTATE, "sg_scene_quiesce: inside a transaction or reader section");
	pthread_mutex_lock(&s->rc.mtx);
	s->rc.hurry++;
	pthread_cond_signal(&s->rc.cond); /* end a batching wait */
	while (s->rc.processed != s->rc.retired)
		pthread_cond_wait(&s->rc.idle_cond, &s->rc.mtx);
	s->rc.hurry--;
	pthread_mutex_unlock(&s->rc.mtx);
	return SG_OK;
}

sg_status sgi_pin_acquire(sg_scene *s, int *pin)
{
	int i;
	pthread_mutex_lock(&s->rc.mtx);
	for (i = 0; i < SGI_MAX_PINS; i++)
		if (!s->rc.pin_used[i]) {
			s->rc.pin_used[i] = 1;
			pthread_mutex_unlock(&s->rc.mtx);
			*pin = i;
			return SG_OK;
		}
	pthread_mutex_unlock(&s->rc.mtx);
	return sgi_err(SG_EFULL, "too many frames in flight (%d pins)", SGI_MAX_PINS);
}

void sgi_pin_release(sg_scene *s, int pin)
{
	sgi_pin_clear(s, pin);
	pthread_mutex_lock(&s->rc.mtx);
	s->rc.pin_used[pin] = 0;
	pthread_mutex_unlock(&s->rc.mtx);
}

sg_status sgi_listener_add(sg_scene *s, sgi_slot_free_cb fn, void *arg)
{
	struct sgi_listener *l = sgi_malloc(sizeof *l);
	if (!l)
		return sgi_err(SG_ENOMEM, "sgi_listener_add");
	l->fn = fn;
	l->arg = arg;
	pthread_mutex_lock(&s->rc.mtx);
	l->next = s->rc.listeners;
	s->rc.listeners = l;
	pthread_mutex_unlock(&s->rc.mtx);
	return SG_OK;
}

void sgi_listener_remove(sg_scene *s, sgi_slot_free_cb fn, void *arg)
{
	struct sgi_listener **pp, *l;
	pthread_mutex_lock(&s->rc.mtx);
	for (pp = &s->rc.listeners; (l = *pp); pp = &l->next)
		if (l->fn == fn && l->arg == arg) {
			*pp = l->next;
			sgi_free(l);
			break;
		}
	pthread_mutex_unlock(&s->rc.mtx);
}
