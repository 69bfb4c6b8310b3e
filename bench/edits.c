/*
 * edits.c — the `edits` scenario of sgbench: what one topology edit costs
 * against the length of the list it changes (fan-out: a group of K
 * children; fan-in: a primitive used by K nodes), for K = kmin, 10 kmin, ...
 * up to kmax.  One JSON object per K, each figure the median of `reps`
 * calls, each call its own commit; it measures, never judges.
 *
 * The scenes of every K are built first and then timed in turns, a block
 * of calls on one K after a block on the next: a target divides the
 * figure at K = 100k by the one at K = 100, and this machine's speed
 * drifts by up to 3x over seconds (the same binary gave 2.0 and 6.0 us for
 * one add_child at K = 1,000 in runs a minute apart), so K after K would
 * divide one speed by another.  A block is short against the drift and
 * long against the cache: the group of K = 100 is warm again after a
 * block's first calls, as it was when timed alone.
 *
 *   add_child_us / remove_child_us  a leaf added to / removed from the group
 *   add_prim_us / remove_prim_us    a node taking / dropping the primitive
 *   txn_child_us                    a transaction moving one of the group's
 *                                   children (its bounds change the group's)
 *   txn_child_hot_us                the same on the first 100 children only
 *   txn_child_wide_us               the same on any child of kmax / K groups
 *                                   of K children each, one scene: every
 *                                   K's children as many (kmax) and as
 *                                   cold, so that K alone differs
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

#define EDITS_BLOCK 100 /* calls per turn */

enum { F_ADD_CHILD, F_REMOVE_CHILD, F_ADD_PRIM, F_REMOVE_PRIM, F_TXN_CHILD, F_TXN_HOT, F_TXN_WIDE, F_COUNT };
static const char *const field[F_COUNT] = {"add_child_us",   "remove_child_us", "add_prim_us",      "remove_prim_us",
                                           "txn_child_us",   "txn_child_hot_us", "txn_child_wide_us"};

/* One K's scene: a group g of k children holding q, k other nodes holding
 * p (the fan-in), and reps spare nodes x to add and remove.  And the wide
 * scene: wn children in groups of k (the first scene itself when k is
 * kmax). */
struct ek {
	long k;
	sg_scene *s, *ws;
	sg_node g, *kid, *x, *wkid;
	long wn;
	sg_prim q, p;
	double build;
	double *t[F_COUNT];
};

static void ek_free(struct ek *e)
{
	int f;
	if (e->ws && e->ws != e->s)
		sg_scene_destroy(e->ws);
	if (e->s)
		sg_scene_destroy(e->s);
	if (e->wkid != e->kid)
		free(e->wkid);
	free(e->kid);
	free(e->x);
	for (f = 0; f < F_COUNT; f++)
		free(e->t[f]);
}

/* Children kid[0 .. n) of a new group each, k to a group, on a grid, each
 * holding q; and, if fan is set, as many nodes holding fan (the fan-in).
 * *g: the last group. */
static int children(sg_scene *s, sg_node *g, sg_node *kid, long n, long k, sg_prim q, const sg_prim *fan)
{
	long i;
	for (i = 0; i < n; i++) {
		float t[3] = {(float)(i % k % 1000), (float)(i % k / 1000), 0};
		sg_node u;
		if (i % 1024 == 0)
			TRY(sg_txn_begin(s));
		if (i % k == 0)
			TRY(sg_node_create(s, g));
		TRY(sg_node_create(s, &kid[i]));
		TRY(sg_node_set_translate(s, kid[i], t));
		TRY(sg_node_add_prim(s, kid[i], q));
		TRY(sg_node_add_child(s, *g, kid[i]));
		if (fan) {
			TRY(sg_node_create(s, &u));
			TRY(sg_node_add_prim(s, u, *fan));
		}
		if (i % 1024 == 1023 || i == n - 1)
			TRY(sg_txn_commit(s));
	}
	return 0;
fail:
	return -1;
}

static int ek_build(struct ek *e, long k, long kmax, int reps)
{
	double t0;
	long i;
	int f;
	memset(e, 0, sizeof *e);
	e->k = k;
	e->kid = calloc((size_t)k, sizeof *e->kid);
	e->x = calloc((size_t)reps, sizeof *e->x);
	for (f = 0; f < F_COUNT; f++)
		if (!(e->t[f] = calloc((size_t)reps, sizeof(double))))
			return -1;
	if (!e->kid || !e->x)
		return -1;
	TRY(sg_scene_create(NULL, &e->s));
	t0 = now_s();
	TRY(quad(e->s, &e->q));
	TRY(quad(e->s, &e->p));
	if (children(e->s, &e->g, e->kid, k, k, e->q, &e->p))
		return -1;
	e->build = now_s() - t0;
	e->ws = e->s;
	e->wkid = e->kid;
	e->wn = k;
	if (k < kmax) {
		sg_node wg;
		sg_prim wq;
		e->wn = kmax / k * k;
		if (!(e->wkid = calloc((size_t)e->wn, sizeof *e->wkid)))
			return -1;
		TRY(sg_scene_create(NULL, &e->ws));
		TRY(quad(e->ws, &wq));
		if (children(e->ws, &wg, e->wkid, e->wn, k, wq, NULL))
			return -1;
		sg_scene_quiesce(e->ws);
	}
	for (i = 0; i < reps; i++) {
		float t[3] = {(float)(i % 1000) + 0.25f, (float)(i % 100), 0};
		TRY(sg_node_create(e->s, &e->x[i]));
		TRY(sg_node_set_translate(e->s, e->x[i], t));
		TRY(sg_node_add_prim(e->s, e->x[i], e->q));
	}
	sg_scene_quiesce(e->s);
	return 0;
fail:
	return -1;
}

/* Calls i0 .. i1-1 of every figure on one K. */
static int ek_block(struct ek *e, long i0, long i1)
{
	sg_scene *s = e->s;
	long i, k = e->k;
	for (i = i0; i < i1; i++) {
		double a = now_s(), b, c, d, x;
		TRY(sg_node_add_child(s, e->g, e->x[i]));
		b = now_s();
		TRY(sg_node_remove_child(s, e->g, e->x[i]));
		c = now_s();
		TRY(sg_node_add_prim(s, e->x[i], e->p));
		d = now_s();
		TRY(sg_node_remove_prim(s, e->x[i], e->p));
		x = now_s();
		e->t[F_ADD_CHILD][i] = b - a;
		e->t[F_REMOVE_CHILD][i] = c - b;
		e->t[F_ADD_PRIM][i] = d - c;
		e->t[F_REMOVE_PRIM][i] = x - d;
	}
	for (i = i0; i < i1; i++) {
		/* Inside the grid, so that the group's bounds need not grow. */
		float t[3] = {(float)((i * 7919) % 1000) * 0.5f, 0.5f, 0};
		double a = now_s();
		TRY(sg_txn_begin(s));
		TRY(sg_node_set_translate(s, e->kid[(i * 7919) % k], t));
		TRY(sg_txn_commit(s));
		e->t[F_TXN_CHILD][i] = now_s() - a;
	}
	/* The same on the first 100 children only: their versions stay in
	 * cache, as every child's does at K = 100, so the difference from
	 * txn_child_us is what cold memory costs, not the lists. */
	for (i = i0; i < i1; i++) {
		float t[3] = {(float)(i % 100) * 0.5f, 0.25f, 0};
		double a = now_s();
		TRY(sg_txn_begin(s));
		TRY(sg_node_set_translate(s, e->kid[(i * 7919) % (k < 100 ? k : 100)], t));
		TRY(sg_txn_commit(s));
		e->t[F_TXN_HOT][i] = now_s() - a;
	}
	for (i = i0; i < i1; i++) {
		float t[3] = {(float)((i * 7919) % k % 1000) * 0.5f, 0.5f, 0};
		double a = now_s();
		TRY(sg_txn_begin(e->ws));
		TRY(sg_node_set_translate(e->ws, e->wkid[(i * 7919) % e->wn], t));
		TRY(sg_txn_commit(e->ws));
		e->t[F_TXN_WIDE][i] = now_s() - a;
	}
	return 0;
fail:
	return -1;
}

int edits_run(long kmin, long kmax, int reps, const char *const *tags, int ntags)
{
	struct ek *e;
	long k, i0, klast = kmin;
	int n = 0, i, f, r = 1;
	for (k = kmin; k <= kmax; k *= 10)
		n++, klast = k;
	if (!n || !(e = calloc((size_t)n, sizeof *e)))
		return 1;
	for (i = 0, k = kmin; i < n; i++, k *= 10)
		if (ek_build(&e[i], k, klast, reps))
			goto out;
	/* In turns, the first K of a round rotated (see the header). */
	for (i0 = 0; i0 < reps; i0 += EDITS_BLOCK) {
		long i1 = i0 + EDITS_BLOCK < reps ? i0 + EDITS_BLOCK : reps;
		for (i = 0; i < n; i++)
			if (ek_block(&e[(i + i0 / EDITS_BLOCK) % n], i0, i1))
				goto out;
	}
	for (i = 0; i < n; i++) {
		struct bj j;
		bj_begin(&j, stdout, tags, ntags);
		bj_str(&j, "backend", sg_backend_name());
		bj_str(&j, "scenario", "edits");
		bj_int(&j, "k", e[i].k);
		bj_int(&j, "reps", reps);
		bj_int(&j, "block", EDITS_BLOCK);
		bj_num(&j, "build_s", e[i].build);
		for (f = 0; f < F_COUNT; f++)
			bj_num(&j, field[f], median_us(e[i].t[f], reps));
		bj_end(&j);
	}
	r = 0;
out:
	for (i = 0; i < n; i++)
		ek_free(&e[i]);
	free(e);
	return r;
}
