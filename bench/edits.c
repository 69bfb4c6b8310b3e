/*
 * edits.c — the `edits` scenario of sgbench: what one topology edit costs
 * against the length of the list it changes (fan-out: a group of K
 * children; fan-in: a primitive used by K nodes), for K = kmin, 10 kmin, ...
 * up to kmax.  One JSON object per K, each figure the median of `reps`
 * calls, each call its own commit; it measures, never judges.
 *
 *   add_child_us / remove_child_us  a leaf added to / removed from the group
 *   add_prim_us / remove_prim_us    a node taking / dropping the primitive
 *   txn_child_us                    a transaction moving one of the group's
 *                                   children (its bounds change the group's)
 *   txn_child_hot_us                the same on the first 100 children only
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "edits.h"
#include "json.h"

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmpd(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double median_us(double *v, int n)
{
	qsort(v, (size_t)n, sizeof *v, cmpd);
	return n ? v[n / 2] * 1e6 : 0;
}

#define TRY(x)                                                                   \
	do {                                                                     \
		if ((x) != SG_OK) {                                              \
			fprintf(stderr, "sgbench edits: %s: %s\n", #x, sg_errmsg()); \
			goto fail;                                               \
		}                                                                \
	} while (0)

/* A unit quad: something with bounds, so that every edit has bounds to
 * keep. */
static sg_status quad(sg_scene *s, sg_prim *p)
{
	static const float pos[12] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
	sg_status st = sg_prim_create(s, SG_QUADS, p);
	return st ? st : sg_prim_set_array(s, *p, SG_ATTR_POSITION, pos, 4, SG_COPY, NULL, NULL);
}

static int one_k(long k, int reps, const char *const *tags, int ntags)
{
	struct bj j;
	sg_scene *s = NULL;
	sg_node g, *kid = calloc((size_t)k, sizeof *kid), *x = calloc((size_t)reps, sizeof *x);
	sg_prim q, p;
	double *ac = calloc((size_t)reps, sizeof(double)), *rc = calloc((size_t)reps, sizeof(double));
	double *ap = calloc((size_t)reps, sizeof(double)), *rp = calloc((size_t)reps, sizeof(double));
	double *tc = calloc((size_t)reps, sizeof(double)), t0, build, m[6];
	long i;
	int r = -1;
	if (!kid || !x || !ac || !rc || !ap || !rp || !tc)
		goto fail;
	TRY(sg_scene_create(NULL, &s));
	t0 = now_s();
	TRY(sg_node_create(s, &g));
	TRY(quad(s, &q));
	TRY(quad(s, &p));
	/* The group's children hold q; K other nodes hold p (the fan-in). */
	for (i = 0; i < k; i++) {
		float t[3] = {(float)(i % 1000), (float)(i / 1000), 0};
		sg_node u;
		if (i % 1024 == 0)
			TRY(sg_txn_begin(s));
		TRY(sg_node_create(s, &kid[i]));
		TRY(sg_node_set_translate(s, kid[i], t));
		TRY(sg_node_add_prim(s, kid[i], q));
		TRY(sg_node_add_child(s, g, kid[i]));
		TRY(sg_node_create(s, &u));
		TRY(sg_node_add_prim(s, u, p));
		if (i % 1024 == 1023 || i == k - 1)
			TRY(sg_txn_commit(s));
	}
	build = now_s() - t0;
	for (i = 0; i < reps; i++) {
		float t[3] = {(float)(i % 1000) + 0.25f, (float)(i % 100), 0};
		TRY(sg_node_create(s, &x[i]));
		TRY(sg_node_set_translate(s, x[i], t));
		TRY(sg_node_add_prim(s, x[i], q));
	}
	sg_scene_quiesce(s);
	for (i = 0; i < reps; i++) {
		double a = now_s(), b, c, d, e;
		TRY(sg_node_add_child(s, g, x[i]));
		b = now_s();
		TRY(sg_node_remove_child(s, g, x[i]));
		c = now_s();
		TRY(sg_node_add_prim(s, x[i], p));
		d = now_s();
		TRY(sg_node_remove_prim(s, x[i], p));
		e = now_s();
		ac[i] = b - a;
		rc[i] = c - b;
		ap[i] = d - c;
		rp[i] = e - d;
	}
	for (i = 0; i < reps; i++) {
		/* Inside the grid, so that the group's bounds need not grow. */
		float t[3] = {(float)((i * 7919) % 1000) * 0.5f, 0.5f, 0};
		double a = now_s();
		TRY(sg_txn_begin(s));
		TRY(sg_node_set_translate(s, kid[(i * 7919) % k], t));
		TRY(sg_txn_commit(s));
		tc[i] = now_s() - a;
	}
	/* The same on the first 100 children only: their versions stay in
	 * cache, as every child's does at K = 100, so the difference from
	 * txn_child_us is what cold memory costs, not the lists. */
	m[0] = median_us(ac, reps);
	m[1] = median_us(rc, reps);
	m[2] = median_us(ap, reps);
	m[3] = median_us(rp, reps);
	m[4] = median_us(tc, reps);
	for (i = 0; i < reps; i++) {
		float t[3] = {(float)(i % 100) * 0.5f, 0.25f, 0};
		double a = now_s();
		TRY(sg_txn_begin(s));
		TRY(sg_node_set_translate(s, kid[(i * 7919) % (k < 100 ? k : 100)], t));
		TRY(sg_txn_commit(s));
		tc[i] = now_s() - a;
	}
	m[5] = median_us(tc, reps);
	bj_begin(&j, stdout, tags, ntags);
	bj_str(&j, "backend", sg_backend_name());
	bj_str(&j, "scenario", "edits");
	bj_int(&j, "k", k);
	bj_int(&j, "reps", reps);
	bj_num(&j, "build_s", build);
	bj_num(&j, "add_child_us", m[0]);
	bj_num(&j, "remove_child_us", m[1]);
	bj_num(&j, "add_prim_us", m[2]);
	bj_num(&j, "remove_prim_us", m[3]);
	bj_num(&j, "txn_child_us", m[4]);
	bj_num(&j, "txn_child_hot_us", m[5]);
	bj_end(&j);
	r = 0;
fail:
	if (s)
		sg_scene_destroy(s);
	free(kid);
	free(x);
	free(ac);
	free(rc);
	free(ap);
	free(rp);
	free(tc);
	return r;
}

int edits_run(long kmin, long kmax, int reps, const char *const *tags, int ntags)
{
	long k;
	for (k = kmin; k <= kmax; k *= 10)
		if (one_k(k, reps, tags, ntags))
			return 1;
	return 0;
}
