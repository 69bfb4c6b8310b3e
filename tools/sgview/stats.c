/*
 * stats.c — sgview's stats line, once a second (what OSG's stats handler
 * shows): frames/s and frame time over the second, the last frame's view
 * and render stage, the writers' transaction latency.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "sgview.h"

double sgv_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

void sgv_stats_init(struct sgv_stats *st)
{
	st->t0 = st->last = sgv_now();
	st->frames = st->total = st->fails = 0;
	st->view_ms = st->render_ms = 0;
	st->cap = 4096;
	st->ms = malloc((size_t)st->cap * sizeof *st->ms);
}

void sgv_stats_frame(struct sgv_stats *st, double ms, double view_ns, double render_ns)
{
	if (st->ms && st->frames < st->cap)
		st->ms[st->frames] = ms;
	st->frames++;
	st->total++;
	st->view_ms = view_ns * 1e-6;
	st->render_ms = render_ns * 1e-6;
}

static int cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

void sgv_stats_maybe_print(struct sgv_stats *st, struct sgv_writers *ws, int force, int quiet)
{
	double t = sgv_now(), dt = t - st->last, p50 = 0, wp50, wmax;
	long n = st->frames < st->cap ? st->frames : st->cap, wn, wfail;
	char wbuf[128] = "";
	if (dt < 1.0 && !force)
		return;
	if (!st->frames && force)
		return;
	if (n && st->ms) {
		qsort(st->ms, (size_t)n, sizeof *st->ms, cmp);
		p50 = st->ms[n / 2];
	}
	sgv_writers_take(ws, &wp50, &wmax, &wn, &wfail);
	if (ws->n)
		snprintf(wbuf, sizeof wbuf, "  writers %.0f/s p50 %.1f us max %.0f us%s", wn / dt, wp50, wmax,
		         wfail ? "  (failures!)" : "");
	if (!quiet)
		printf("sgview: %6.1f s  frames %ld  %.1f fps  frame %.2f ms  view %.2f ms  render %.2f ms%s\n",
		       t - st->t0, st->total, st->frames / dt, p50, st->view_ms, st->render_ms, wbuf);
	fflush(stdout);
	st->fails += wfail;
	st->frames = 0;
	st->last = t;
}

void sgv_stats_free(struct sgv_stats *st)
{
	free(st->ms);
	st->ms = NULL;
}
