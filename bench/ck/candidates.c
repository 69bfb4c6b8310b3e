/*
 * candidates.c — ConcurrencyKit in the core, measured against what the
 * core does now, at the two places where ck was a candidate and the code
 * has a concurrent handoff (bench/ck/run.sh builds and runs it; results
 * and decisions in docs/epoch.md).
 *
 *   candidates handoff SECONDS
 *     The pipe's stage handoff (render/pipe.c stage_post/stage_wait): one
 *     thread posts a job, another runs it, the poster waits for it.
 *       mutex: pthread mutex + condition variable, as pipe.c does;
 *       ring:  ck_ring SPSC (one slot) plus a done flag, both sides
 *              spinning with ck_pr_stall and yielding, no kernel wait.
 *     Reports round trips per second and the two threads' CPU time per
 *     wall second (1.0 = one core).
 *
 *   candidates returns SECONDS
 *     The pool's return list (pool.c sgi_pool_return / drain_returns): the
 *     reclaimer hands slots back one at a time while a writer drains the
 *     list whenever it is non-empty.
 *       mutex: pthread mutex around an intrusive list, as pool.c does;
 *       stack: ck_stack_push_upmc / ck_stack_batch_pop_upmc.
 *     Reports slots handed back per second.
 *
 *   candidates freelist SECONDS
 *     The pool's free list is writer-private (write lock): no concurrency.
 *     Take 1000 slots and give them back, over and over, on a 1M-slot pool
 *     with half the slots taken at random: the intrusive list (pool.c)
 *     against ck_bitmap (first free bit from the start, as an allocator
 *     that prefers low slots would).  Reports operations per second.
 */
#include <ck_bitmap.h>
#include <ck_pr.h>
#include <ck_ring.h>
#include <ck_stack.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double cpu(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double secs;
static atomic_int stop;

/* ------------------------------------------------------------ handoff */
struct mq { pthread_mutex_t m; pthread_cond_t c; int busy; long done; };
static struct mq mq = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER, 0, 0};
static double worker_cpu;

static void *mq_worker(void *a)
{
	double c0 = cpu();
	(void)a;
	pthread_mutex_lock(&mq.m);
	for (;;) {
		while (!mq.busy && !atomic_load(&stop))
			pthread_cond_wait(&mq.c, &mq.m);
		if (!mq.busy)
			break;
		mq.done++; /* the job */
		mq.busy = 0;
		pthread_cond_broadcast(&mq.c);
	}
	pthread_mutex_unlock(&mq.m);
	worker_cpu = cpu() - c0;
	return NULL;
}

static ck_ring_t ring;
static ck_ring_buffer_t rbuf[2];
static long ring_done;
static int ring_flag;

static void spin_wait(int *f, int want)
{
	int n = 0;
	while (ck_pr_load_int(f) != want) {
		if (++n < 64)
			ck_pr_stall();
		else {
			sched_yield();
			n = 0;
		}
		if (atomic_load(&stop) && want == 1)
			return;
	}
}

static void *ring_worker(void *a)
{
	double c0 = cpu();
	void *job;
	int n = 0;
	(void)a;
	while (!atomic_load(&stop)) {
		if (!ck_ring_dequeue_spsc(&ring, rbuf, &job)) {
			if (++n < 64)
				ck_pr_stall();
			else {
				sched_yield();
				n = 0;
			}
			continue;
		}
		ring_done++;
		ck_pr_fence_store(); /* the job's effects before "done" */
		ck_pr_store_int(&ring_flag, 1);
	}
	worker_cpu = cpu() - c0;
	return NULL;
}

static void handoff(void)
{
	pthread_t th;
	long n;
	double t0, c0, el, mine;
	/* mutex + condvar */
	atomic_store(&stop, 0);
	pthread_create(&th, NULL, mq_worker, NULL);
	t0 = now();
	c0 = cpu();
	for (n = 0; now() - t0 < secs; n++) {
		pthread_mutex_lock(&mq.m);
		mq.busy = 1;
		pthread_cond_broadcast(&mq.c);
		while (mq.busy)
			pthread_cond_wait(&mq.c, &mq.m);
		pthread_mutex_unlock(&mq.m);
	}
	el = now() - t0;
	mine = cpu() - c0;
	pthread_mutex_lock(&mq.m);
	atomic_store(&stop, 1);
	pthread_cond_broadcast(&mq.c);
	pthread_mutex_unlock(&mq.m);
	pthread_join(th, NULL);
	printf("{\"bench\":\"handoff\",\"how\":\"mutex\",\"round_trips_per_s\":%.0f,\"us_per_round_trip\":%.2f,"
	       "\"cpu_per_wall\":%.2f}\n", n / el, el / n * 1e6, (mine + worker_cpu) / el);
	/* ck_ring SPSC */
	ck_ring_init(&ring, 2);
	atomic_store(&stop, 0);
	pthread_create(&th, NULL, ring_worker, NULL);
	t0 = now();
	c0 = cpu();
	for (n = 0; now() - t0 < secs; n++) {
		ck_pr_store_int(&ring_flag, 0);
		while (!ck_ring_enqueue_spsc(&ring, rbuf, &ring_flag))
			ck_pr_stall();
		spin_wait(&ring_flag, 1);
	}
	el = now() - t0;
	mine = cpu() - c0;
	atomic_store(&stop, 1);
	pthread_join(th, NULL);
	printf("{\"bench\":\"handoff\",\"how\":\"ck_ring\",\"round_trips_per_s\":%.0f,\"us_per_round_trip\":%.2f,"
	       "\"cpu_per_wall\":%.2f}\n", n / el, el / n * 1e6, (mine + worker_cpu) / el);
}

/* ------------------------------------------------------------ returns */
#define NSLOT (1 << 16)
struct slot { uint32_t next; ck_stack_entry_t e; };
static struct slot slots[NSLOT];
static pthread_mutex_t rm = PTHREAD_MUTEX_INITIALIZER;
static uint32_t ret_head = UINT32_MAX;
static ck_stack_t cks = CK_STACK_INITIALIZER;
static atomic_long handed, drained;
static int use_ck;

static void *reclaimer(void *a)
{
	uint32_t i = 0;
	(void)a;
	while (!atomic_load(&stop)) {
		/* Only hand back what the writer has drained: a slot is on one
		 * list at a time, as in the pool. */
		if (atomic_load(&handed) - atomic_load(&drained) >= NSLOT / 2) {
			sched_yield();
			continue;
		}
		i = (i + 1) % NSLOT;
		if (use_ck)
			ck_stack_push_upmc(&cks, &slots[i].e);
		else {
			pthread_mutex_lock(&rm);
			slots[i].next = ret_head;
			ret_head = i;
			pthread_mutex_unlock(&rm);
		}
		atomic_fetch_add(&handed, 1);
	}
	return NULL;
}

static void returns(void)
{
	int k;
	for (k = 0; k < 2; k++) {
		pthread_t th;
		double t0, el;
		use_ck = k;
		atomic_store(&stop, 0);
		atomic_store(&handed, 0);
		atomic_store(&drained, 0);
		pthread_create(&th, NULL, reclaimer, NULL);
		t0 = now();
		while ((el = now() - t0) < secs) {
			long n = 0;
			if (use_ck) {
				ck_stack_entry_t *e = ck_stack_batch_pop_upmc(&cks);
				for (; e; e = e->next)
					n++;
			} else {
				uint32_t h;
				pthread_mutex_lock(&rm);
				h = ret_head;
				ret_head = UINT32_MAX;
				pthread_mutex_unlock(&rm);
				for (; h != UINT32_MAX; h = slots[h].next)
					n++;
			}
			atomic_fetch_add(&drained, n);
		}
		atomic_store(&stop, 1);
		pthread_join(th, NULL);
		printf("{\"bench\":\"returns\",\"how\":\"%s\",\"slots_per_s\":%.0f}\n", k ? "ck_stack" : "mutex",
		       atomic_load(&drained) / el);
	}
}

/* ----------------------------------------------------------- freelist */
static void freelist(void)
{
	enum { N = 1 << 20 };
	uint32_t *next = malloc(N * sizeof *next), head = UINT32_MAX, i;
	unsigned bytes = ck_bitmap_size(N);
	ck_bitmap_t *bm = malloc(bytes);
	unsigned seed = 7;
	long n;
	double t0, el;
	ck_bitmap_init(bm, N, false);
	for (i = 0; i < N; i++) /* half free, at random */
		if (rand_r(&seed) & 1) {
			next[i] = head;
			head = i;
			ck_bitmap_set(bm, i);
		}
	/* Steady state: take 1000 slots, give them back, again. */
	{
		uint32_t taken[1000];
		int j;
		t0 = now();
		for (n = 0; now() - t0 < secs; n += 2000) {
			for (j = 0; j < 1000; j++) {
				taken[j] = head;
				head = next[head];
			}
			for (j = 999; j >= 0; j--) {
				next[taken[j]] = head;
				head = taken[j];
			}
		}
		el = now() - t0;
		printf("{\"bench\":\"freelist\",\"how\":\"list\",\"ops_per_s\":%.0f}\n", n / el);
		t0 = now();
		for (n = 0; now() - t0 < secs; n += 2000) {
			for (j = 0; j < 1000; j++) {
				ck_bitmap_iterator_t it;
				unsigned int bit = 0;
				ck_bitmap_iterator_init(&it, bm);
				if (!ck_bitmap_next(bm, &it, &bit))
					break;
				ck_bitmap_reset(bm, bit);
				taken[j] = bit;
			}
			for (j = 0; j < 1000; j++)
				ck_bitmap_set(bm, taken[j]);
		}
		el = now() - t0;
		printf("{\"bench\":\"freelist\",\"how\":\"ck_bitmap\",\"ops_per_s\":%.0f}\n", n / el);
	}
	free(next);
	free(bm);
}

int main(int argc, char **argv)
{
	if (argc != 3) {
		fprintf(stderr, "usage: candidates handoff|returns|freelist SECONDS\n");
		return 2;
	}
	secs = atof(argv[2]);
	if (!strcmp(argv[1], "handoff"))
		handoff();
	else if (!strcmp(argv[1], "returns"))
		returns();
	else if (!strcmp(argv[1], "freelist"))
		freelist();
	else
		return 2;
	return 0;
}
