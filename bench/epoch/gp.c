/*
 * gp.c — measures what the epoch backend's grace period costs the
 * reclaimer thread, polled with sleeps (the backend's way) against
 * ck_epoch_synchronize (ck's busy-wait), while 2 reader threads keep
 * reader sections open in a loop.  bench/epoch/run.sh builds and runs it.
 *
 *   gp MODE PATTERN SECONDS
 *     MODE     poll: sgi_sync_grace_period, as the backend does it
 *              spin: ck_epoch_synchronize on the same ck_epoch_t
 *     PATTERN  tight: back-to-back empty sections (lock, unlock, lock ...)
 *              long:  back-to-back sections each held ~1 ms (busy), like
 *                     view stages traversing a scene
 *
 * The backend's own source is compiled into this program (#include below),
 * so the readers use sgi_sync_read_lock/unlock and the poll mode is the
 * backend's code, not a copy; the spin mode calls
 * ck_epoch_synchronize_wait(&epoch_global, NULL, NULL), which is what
 * ck_epoch_synchronize does.  Prints one JSON line: grace periods per
 * second, their mean and max latency, the reclaimer thread's CPU time per
 * wall second (CLOCK_THREAD_CPUTIME_ID; 1.0 = one core), and the readers'
 * sections per second.
 */
#include "../../variants/epoch/sync_epoch.c"

#include <stdatomic.h>
#include <string.h>

static atomic_int stop;
static atomic_long sections;
static struct sgi_sync *sy;
static int pattern_long;

static double now(clockid_t c)
{
	struct timespec ts;
	clock_gettime(c, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void *reader(void *a)
{
	long n = 0;
	(void)a;
	while (!atomic_load_explicit(&stop, memory_order_relaxed)) {
		sgi_sync_read_lock(sy);
		if (pattern_long) {
			double end = now(CLOCK_MONOTONIC) + 1e-3;
			while (now(CLOCK_MONOTONIC) < end)
				;
		}
		sgi_sync_read_unlock(sy);
		n++;
	}
	sgi_sync_thread_offline(sy);
	atomic_fetch_add(&sections, n);
	return NULL;
}

int main(int argc, char **argv)
{
	pthread_t th[2];
	double t0, c0, t1, c1, worst = 0, sum = 0;
	long n = 0;
	int i, spin;
	double secs;
	if (argc != 4 || (strcmp(argv[1], "poll") && strcmp(argv[1], "spin")) ||
	    (strcmp(argv[2], "tight") && strcmp(argv[2], "long")) || (secs = atof(argv[3])) <= 0) {
		fprintf(stderr, "usage: gp poll|spin tight|long SECONDS\n");
		return 2;
	}
	spin = !strcmp(argv[1], "spin");
	pattern_long = !strcmp(argv[2], "long");
	if (sgi_sync_create(&sy) != 0)
		return 1;
	for (i = 0; i < 2; i++)
		pthread_create(&th[i], NULL, reader, NULL);
	/* Let both readers register and start. */
	{
		struct timespec ts = { 0, 50000000 };
		nanosleep(&ts, NULL);
	}
	t0 = now(CLOCK_MONOTONIC);
	c0 = now(CLOCK_THREAD_CPUTIME_ID);
	do {
		double a = now(CLOCK_MONOTONIC), d;
		if (spin)
			ck_epoch_synchronize_wait(&epoch_global, NULL, NULL);
		else
			sgi_sync_grace_period(sy);
		d = now(CLOCK_MONOTONIC) - a;
		sum += d;
		if (d > worst)
			worst = d;
		n++;
	} while (now(CLOCK_MONOTONIC) - t0 < secs);
	t1 = now(CLOCK_MONOTONIC);
	c1 = now(CLOCK_THREAD_CPUTIME_ID);
	atomic_store(&stop, 1);
	for (i = 0; i < 2; i++)
		pthread_join(th[i], NULL);
	printf("{\"mode\":\"%s\",\"readers\":\"%s\",\"grace_periods_per_s\":%.4g,\"grace_period_us_mean\":%.1f,"
	       "\"grace_period_us_max\":%.1f,\"reclaimer_cpu_per_wall_s\":%.3f,\"read_sections_per_s\":%.4g}\n",
	       argv[1], argv[2], n / (t1 - t0), sum / n * 1e6, worst * 1e6, (c1 - c0) / (t1 - t0),
	       (double)atomic_load(&sections) / (t1 - t0));
	sgi_sync_destroy(sy);
	return 0;
}
