/*
 * flavours.c — measures what the rcu backend asks of liburcu, for one
 * flavour (chosen at compile time by the build: -DFLAVOUR_MEMB/MB/QSBR/BP):
 * the cost of a reader section (lock + unlock, as a frame or a getter takes
 * one) and the latency of a grace period (synchronize_rcu, as the
 * reclaimer waits for one) while 2 readers loop.  Prints one JSON line.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#if defined(FLAVOUR_QSBR)
#include <urcu-qsbr.h>
#define NAME "qsbr"
#elif defined(FLAVOUR_BP)
#include <urcu-bp.h>
#define NAME "bp"
#elif defined(FLAVOUR_MB)
#define RCU_MB
#include <urcu.h>
#define NAME "mb"
#else
#include <urcu.h>
#define NAME "memb"
#endif

static atomic_int stop;
static atomic_long sections;

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void *reader(void *a)
{
	long n = 0;
	(void)a;
	rcu_register_thread();
	while (!atomic_load_explicit(&stop, memory_order_relaxed)) {
		int i;
		for (i = 0; i < 1000; i++) {
			rcu_read_lock();
			rcu_read_unlock();
		}
		n += 1000;
#if defined(FLAVOUR_QSBR)
		rcu_quiescent_state(); /* qsbr makes every reader announce this */
#endif
	}
	rcu_unregister_thread();
	atomic_fetch_add(&sections, n);
	return NULL;
}

int main(void)
{
	pthread_t th[2];
	double t0, gp = 0, worst = 0;
	int i, n = 200;
	for (i = 0; i < 2; i++)
		pthread_create(&th[i], NULL, reader, NULL);
	t0 = now();
	for (i = 0; i < n; i++) {
		double a = now(), d;
		synchronize_rcu();
		d = now() - a;
		gp += d;
		if (d > worst)
			worst = d;
	}
	atomic_store(&stop, 1);
	for (i = 0; i < 2; i++)
		pthread_join(th[i], NULL);
	printf("{\"flavour\":\"%s\",\"read_sections_per_s\":%.3g,\"grace_period_us_mean\":%.1f,\"grace_period_us_max\":%.1f}\n",
	       NAME, (double)atomic_load(&sections) / (now() - t0), gp / n * 1e6, worst * 1e6);
	return 0;
}
