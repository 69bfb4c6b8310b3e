/*
 * writers.c — sgview's writer threads: each commits transactions that
 * animate the scene (the model spins; leaves of the benchmark scene move
 * about their place) at a fixed rate, and records how long each took from
 * begin to commit: on mutex a writer waits for frames, on rcu and epoch
 * only for other writers.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sgview.h"

struct sgv_writer {
	int id;
	struct sgv_writers *ws;
	struct sgv_world *world;
	double rate;
	pthread_mutex_t mtx; /* lat, n, failed: the writer and the stats line */
	double *lat;
	long n, cap, failed;
};

static void sleep_until(double t)
{
	struct timespec ts;
	ts.tv_sec = (time_t)t;
	ts.tv_nsec = (long)((t - (double)ts.tv_sec) * 1e9);
	clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
}

/* One transaction: the spin node's angle, or one leaf's place. */
static sg_status step(struct sgv_writer *w, long k, unsigned *seed)
{
	sg_scene *s = w->world->s;
	sg_status st;
	if ((st = sg_txn_begin(s)))
		return st;
	if (w->world->is_model) {
		static const float up[3] = {0, 1, 0};
		st = sg_node_set_rotate(s, w->world->spin, (float)(0.02 * (double)k * (w->id + 1)), up);
	} else {
		struct boxes *b = &w->world->boxes;
		long i = (long)(rand_r(seed) % (unsigned)b->n);
		float t[3];
		memcpy(t, b->home[i], sizeof t);
		t[2] += 0.5f * (float)sin(0.1 * (double)k);
		st = sg_node_set_translate(s, b->leaf[i], t);
	}
	if (st) {
		sg_txn_abort(s);
		return st;
	}
	return sg_txn_commit(s);
}

static void *writer_main(void *arg)
{
	struct sgv_writer *w = arg;
	unsigned seed = 12345u + (unsigned)w->id;
	double next = sgv_now();
	long k;
	for (k = 0; !atomic_load(&w->ws->stop); k++) {
		double t0 = sgv_now(), us;
		sg_status st = step(w, k, &seed);
		us = (sgv_now() - t0) * 1e6;
		pthread_mutex_lock(&w->mtx);
		if (st)
			w->failed++;
		else if (w->n < w->cap)
			w->lat[w->n++] = us;
		pthread_mutex_unlock(&w->mtx);
		if (w->rate > 0) {
			next += 1.0 / w->rate;
			sleep_until(next);
		}
	}
	return NULL;
}

int sgv_writers_start(struct sgv_writers *ws, struct sgv_world *world, const struct sgv_opts *o)
{
	int i;
	memset(ws, 0, sizeof *ws);
	if (!o->writers)
		return 0;
	ws->t = calloc((size_t)o->writers, sizeof *ws->t);
	ws->w = calloc((size_t)o->writers, sizeof *ws->w);
	if (!ws->t || !ws->w)
		return -1;
	for (i = 0; i < o->writers; i++) {
		struct sgv_writer *w = &ws->w[i];
		w->id = i;
		w->ws = ws;
		w->world = world;
		w->rate = o->rate;
		w->cap = 1 << 16; /* samples a second: more are not kept */
		pthread_mutex_init(&w->mtx, NULL);
		if (!(w->lat = malloc((size_t)w->cap * sizeof *w->lat)) ||
		    pthread_create(&ws->t[i], NULL, writer_main, w)) {
			free(w->lat);
			pthread_mutex_destroy(&w->mtx);
			sgv_writers_stop(ws);
			return -1;
		}
		ws->n++;
	}
	return 0;
}

static int cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

void sgv_writers_take(struct sgv_writers *ws, double *p50, double *max, long *count, long *failed)
{
	double *all = NULL;
	long n = 0, i, tot = 0;
	int k;
	*p50 = *max = 0;
	*count = *failed = 0;
	for (k = 0; k < ws->n; k++)
		tot += ws->w[k].cap;
	if (!ws->n || !(all = malloc((size_t)tot * sizeof *all)))
		return;
	for (k = 0; k < ws->n; k++) {
		struct sgv_writer *w = &ws->w[k];
		pthread_mutex_lock(&w->mtx);
		for (i = 0; i < w->n; i++)
			all[n++] = w->lat[i];
		w->n = 0;
		*failed += w->failed;
		w->failed = 0;
		pthread_mutex_unlock(&w->mtx);
	}
	if (n) {
		qsort(all, (size_t)n, sizeof *all, cmp);
		*p50 = all[n / 2];
		*max = all[n - 1];
	}
	*count = n;
	free(all);
}

void sgv_writers_stop(struct sgv_writers *ws)
{
	int i;
	atomic_store(&ws->stop, 1);
	for (i = 0; i < ws->n; i++) {
		pthread_join(ws->t[i], NULL);
		free(ws->w[i].lat);
		pthread_mutex_destroy(&ws->w[i].mtx);
	}
	free(ws->t);
	free(ws->w);
	ws->t = NULL;
	ws->w = NULL;
	ws->n = 0;
}
