/*
 * writers.c — several writer threads build one scene while a reader
 * traverses it (paper 3 and 4.4).
 *
 *   sg_writers [--writers N] [--boxes N] [--moves N]
 *
 * Each writer builds a group of N boxes (a node holding a triangle
 * primitive with positions and normals, under a translation), one box per
 * transaction, so a reader sees every box whole or not at all.  Writers
 * 0 .. N-2 hang their group under the root first and fill it in place; the
 * last writer builds its group detached and makes it visible in one call,
 * sg_node_merge (the paper's "asynchronous model loader").  Then every
 * writer moves its group a few times, holding its node lock over a
 * transaction that edits two attributes, and puts it back.
 *
 * Meanwhile a reader thread traverses the graph in reader sections and
 * checks what each snapshot must show: every box complete (one primitive,
 * 36 positions and 36 normals), the merged group either absent or with all
 * its boxes, groups never shrinking, snapshots never going back.
 *
 * At the end the program checks the counts, the root's bounds and that
 * every superseded version was reclaimed, and prints what it did.  Every
 * call's status is checked; any failure or violated check exits 1.
 */
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sg/sg.h"

#define BOX_VERTS 36
#define BOX_STEP 1.5f /* spacing of boxes in a group */

static void report(const char *who, const char *file, int line, const char *what, sg_status st)
{
	fprintf(stderr, "sg_writers: %s: %s:%d: %s: %s (%s)\n", who, file, line, what, sg_strerror(st),
	        sg_errmsg());
}

/* Checks a library call; on failure reports it and returns -1. */
#define CHECK(who, call)                                                        \
	do {                                                                    \
		sg_status st_ = (call);                                         \
		if (st_ != SG_OK) {                                             \
			report((who), __FILE__, __LINE__, #call, st_);          \
			return -1;                                              \
		}                                                               \
	} while (0)

/* Checks an invariant of the example itself. */
#define EXPECT(who, cond, ...)                                                  \
	do {                                                                    \
		if (!(cond)) {                                                  \
			fprintf(stderr, "sg_writers: %s: check failed: ", (who)); \
			fprintf(stderr, __VA_ARGS__);                           \
			fputc('\n', stderr);                                    \
			return -1;                                              \
		}                                                               \
	} while (0)

/* ------------------------------------------------------------- geometry */
static float box_pos[BOX_VERTS * 3], box_nrm[BOX_VERTS * 3];

/* A unit box centred on the origin: 12 triangles, counter-clockwise seen
 * from outside, flat per-face normals. */
static void build_box(void)
{
	int f, v = 0;
	for (f = 0; f < 6; f++) {
		int axis = f / 2, u = (axis + 1) % 3, w = (axis + 2) % 3;
		float sign = f % 2 ? -1.0f : 1.0f;
		/* Corners of the face in order (u, w) = (-,-) (+,-) (+,+) (-,+):
		 * counter-clockwise around +axis because u x w = axis. */
		static const float cu[4] = {-0.5f, 0.5f, 0.5f, -0.5f}, cw[4] = {-0.5f, -0.5f, 0.5f, 0.5f};
		static const int tri[6] = {0, 1, 2, 0, 2, 3};
		int k;
		for (k = 0; k < 6; k++) {
			/* On the negative face the same order is clockwise seen
			 * from outside: swap u and w there. */
			int c = tri[k];
			float *p = &box_pos[3 * v], *n = &box_nrm[3 * v];
			p[axis] = 0.5f * sign;
			p[u] = sign > 0 ? cu[c] : cw[c];
			p[w] = sign > 0 ? cw[c] : cu[c];
			n[0] = n[1] = n[2] = 0.0f;
			n[axis] = sign;
			v++;
		}
	}
}

/* --------------------------------------------------------------- layout */
struct config {
	int writers, boxes, moves;
	int cols;      /* boxes per row in a group */
	float spacing; /* distance between groups along x */
};

static void group_origin(const struct config *c, int id, float t[3])
{
	t[0] = c->spacing * (float)id;
	t[1] = 0.0f;
	t[2] = 0.0f;
}

static void box_origin(const struct config *c, int k, float t[3])
{
	t[0] = BOX_STEP * (float)(k % c->cols);
	t[1] = BOX_STEP * (float)(k / c->cols);
	t[2] = 0.0f;
}

/* -------------------------------------------------------------- writers */
struct writer {
	const struct config *cfg;
	sg_scene *s;
	sg_node root;
	int id;
	int detached;       /* builds its group detached, then merges it */
	char who[32];
	sg_node group;
	uint64_t commits;   /* transactions this writer committed */
	uint64_t merge_seq; /* the scene's commit number just after the merge */
	double txn_ms, txn_max_ms; /* time in sg_txn_begin..commit, waits included */
	int rc;
};

/* Inside the caller's transaction: one box node with its primitive. */
static int add_box(struct writer *w, int k)
{
	sg_scene *s = w->s;
	sg_node n;
	sg_prim p;
	float t[3];
	char name[SG_NAME_MAX];
	CHECK(w->who, sg_node_create(s, &n));
	snprintf(name, sizeof name, "box %d.%d", w->id, k);
	CHECK(w->who, sg_node_set_name(s, n, name));
	box_origin(w->cfg, k, t);
	CHECK(w->who, sg_node_set_translate(s, n, t));
	CHECK(w->who, sg_prim_create(s, SG_TRIANGLES, &p));
	CHECK(w->who, sg_prim_set_array(s, p, SG_ATTR_POSITION, box_pos, BOX_VERTS, SG_COPY, NULL, NULL));
	CHECK(w->who, sg_prim_set_array(s, p, SG_ATTR_NORMAL, box_nrm, BOX_VERTS, SG_COPY, NULL, NULL));
	CHECK(w->who, sg_node_add_prim(s, n, p));
	CHECK(w->who, sg_node_add_child(s, w->group, n));
	return 0;
}

/* Inside the caller's transaction: the writer's group node. */
static int make_group(struct writer *w)
{
	sg_scene *s = w->s;
	char name[SG_NAME_MAX];
	float t[3];
	CHECK(w->who, sg_node_create(s, &w->group));
	snprintf(name, sizeof name, "group %d%s", w->id, w->detached ? " merged" : "");
	CHECK(w->who, sg_node_set_name(s, w->group, name));
	group_origin(w->cfg, w->id, t);
	CHECK(w->who, sg_node_set_translate(s, w->group, t));
	if (!w->detached)
		CHECK(w->who, sg_node_add_child(s, w->root, w->group));
	return 0;
}

static double now_ms(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

/* Runs body(w, arg) as one transaction; aborts it if the body fails.
 * Times it from before sg_txn_begin (which waits for the writer
 * serialization and, on the mutex backend, for open reader sections). */
static int in_txn(struct writer *w, int (*body)(struct writer *, int), int arg)
{
	double t0 = now_ms(), dt;
	CHECK(w->who, sg_txn_begin(w->s));
	if (body(w, arg) != 0) {
		sg_status st = sg_txn_abort(w->s);
		if (st != SG_OK)
			report(w->who, __FILE__, __LINE__, "sg_txn_abort", st);
		return -1;
	}
	CHECK(w->who, sg_txn_commit(w->s));
	dt = now_ms() - t0;
	w->txn_ms += dt;
	if (dt > w->txn_max_ms)
		w->txn_max_ms = dt;
	w->commits++;
	return 0;
}

static int make_group_body(struct writer *w, int unused)
{
	(void)unused;
	return make_group(w);
}

/* Moves the group (step >= 0: up by a little; -1: back home) and counts
 * the move in its user value: two attributes in one transaction. */
static int move_body(struct writer *w, int step)
{
	float t[3];
	group_origin(w->cfg, w->id, t);
	if (step >= 0)
		t[1] = 0.25f * (float)(step % 8 + 1);
	CHECK(w->who, sg_node_set_translate(w->s, w->group, t));
	CHECK(w->who, sg_node_set_user(w->s, w->group, (uint64_t)(step + 1)));
	return 0;
}

/* Node lock (paper 4.4) around a transaction that edits the node. */
static int locked_move(struct writer *w, int step)
{
	int rc;
	CHECK(w->who, sg_node_lock(w->s, w->group));
	rc = in_txn(w, move_body, step);
	CHECK(w->who, sg_node_unlock(w->s, w->group));
	return rc;
}

static int writer_run(struct writer *w)
{
	int k;
	if (in_txn(w, make_group_body, 0) != 0)
		return -1;
	for (k = 0; k < w->cfg->boxes; k++)
		if (in_txn(w, add_box, k) != 0)
			return -1;
	if (w->detached) {
		sg_scene_stats st;
		/* One writer call outside a transaction: its own transaction. */
		CHECK(w->who, sg_node_merge(w->s, w->root, w->group));
		w->commits++;
		CHECK(w->who, sg_scene_stats_get(w->s, &st));
		w->merge_seq = st.seq;
	}
	for (k = 0; k < w->cfg->moves; k++)
		if (locked_move(w, k) != 0)
			return -1;
	return locked_move(w, -1);
}

static void *writer_main(void *arg)
{
	struct writer *w = arg;
	w->rc = writer_run(w);
	return NULL;
}

/* --------------------------------------------------------------- reader */
struct reader {
	const struct config *cfg;
	sg_scene *s;
	sg_node root;
	atomic_int *stop;
	const char *who;
	sg_node *kids;   /* scratch, cfg->boxes + cfg->writers entries */
	size_t cap;
	int *last_count; /* per writer: boxes seen in its group last time */
	uint64_t sections, first_seq, last_seq, max_nodes;
	int rc;
};

static int check_box(struct reader *r, sg_node n)
{
	sg_prim p;
	size_t np, nc;
	uint32_t pos, nrm;
	char name[SG_NAME_MAX];
	CHECK(r->who, sg_node_get_name(r->s, n, name, sizeof name));
	EXPECT(r->who, !strncmp(name, "box ", 4), "a group holds \"%s\", not a box", name);
	CHECK(r->who, sg_node_get_children(r->s, n, NULL, 0, &nc));
	CHECK(r->who, sg_node_get_prims(r->s, n, &p, 1, &np));
	EXPECT(r->who, nc == 0 && np == 1, "%s has %zu children, %zu primitives (want 0, 1)", name, nc, np);
	CHECK(r->who, sg_prim_get_count(r->s, p, SG_ATTR_POSITION, &pos));
	CHECK(r->who, sg_prim_get_count(r->s, p, SG_ATTR_NORMAL, &nrm));
	EXPECT(r->who, pos == BOX_VERTS && nrm == BOX_VERTS, "%s is half built: %u positions, %u normals", name,
	       pos, nrm);
	return 0;
}

/* One traversal; called inside a reader section, so every getter below
 * reads the same snapshot. */
static int traverse(struct reader *r, uint64_t *nodes)
{
	sg_node groups[64];
	size_t ng, g;
	CHECK(r->who, sg_node_get_children(r->s, r->root, groups, 64, &ng));
	EXPECT(r->who, ng <= (size_t)r->cfg->writers, "root has %zu children, more than %d writers", ng,
	       r->cfg->writers);
	*nodes = 1 + ng;
	for (g = 0; g < ng; g++) {
		char name[SG_NAME_MAX];
		int id, merged;
		size_t nb, b;
		CHECK(r->who, sg_node_get_name(r->s, groups[g], name, sizeof name));
		EXPECT(r->who, sscanf(name, "group %d", &id) == 1 && id >= 0 && id < r->cfg->writers,
		       "root holds \"%s\"", name);
		merged = strstr(name, "merged") != NULL;
		CHECK(r->who, sg_node_get_children(r->s, groups[g], r->kids, r->cap, &nb));
		EXPECT(r->who, nb <= (size_t)r->cfg->boxes, "%s has %zu boxes", name, nb);
		EXPECT(r->who, !merged || nb == (size_t)r->cfg->boxes,
		       "%s is visible with %zu of its %d boxes: the merge was not atomic", name, nb,
		       r->cfg->boxes);
		EXPECT(r->who, (int)nb >= r->last_count[id], "%s shrank from %d to %zu boxes", name,
		       r->last_count[id], nb);
		r->last_count[id] = (int)nb;
		for (b = 0; b < nb; b++)
			if (check_box(r, r->kids[b]) != 0)
				return -1;
		*nodes += nb;
	}
	return 0;
}

static int reader_run(struct reader *r)
{
	int last = 0;
	while (!last) {
		uint64_t seq, nodes = 0;
		int rc;
		/* Read the flag before the section: the last section then
		 * starts after every writer finished. */
		last = atomic_load(r->stop);
		CHECK(r->who, sg_read_begin(r->s));
		seq = sg_read_seq(r->s);
		rc = traverse(r, &nodes);
		CHECK(r->who, sg_read_end(r->s));
		if (rc != 0)
			return -1;
		EXPECT(r->who, seq >= r->last_seq, "snapshot went back from %llu to %llu",
		       (unsigned long long)r->last_seq, (unsigned long long)seq);
		if (!r->sections)
			r->first_seq = seq;
		r->last_seq = seq;
		r->sections++;
		if (nodes > r->max_nodes)
			r->max_nodes = nodes;
		sched_yield();
	}
	return 0;
}

static void *reader_main(void *arg)
{
	struct reader *r = arg;
	r->rc = reader_run(r);
	return NULL;
}

/* ----------------------------------------------------------------- main */
static int parse_int(const char *s, int lo, int hi, int *out)
{
	char *end;
	long v = strtol(s, &end, 10);
	if (!*s || *end || v < lo || v > hi)
		return -1;
	*out = (int)v;
	return 0;
}

static int usage(const char *argv0)
{
	fprintf(stderr, "usage: %s [--writers 1..64] [--boxes 1..100000] [--moves 0..100000]\n", argv0);
	return 2;
}

static int near(float a, float b) { return fabsf(a - b) <= 1e-4f * (1.0f + fabsf(b)); }

static int make_root(sg_scene *s, sg_node *root)
{
	CHECK("main", sg_node_create(s, root));
	CHECK("main", sg_node_set_name(s, *root, "root"));
	return 0;
}

/* After every thread has finished: wait for the reclaimer, then read. */
static int final_state(sg_scene *s, sg_node root, sg_scene_stats *st, sg_bounds *bd)
{
	CHECK("main", sg_scene_quiesce(s));
	CHECK("main", sg_scene_stats_get(s, st));
	CHECK("main", sg_node_get_bounds(s, root, bd));
	return 0;
}

static int run(struct config *cfg)
{
	const char *who = "main";
	sg_scene *s = NULL;
	sg_node root;
	struct writer *w = NULL;
	struct reader r;
	pthread_t *wt = NULL, rt;
	atomic_int stop = 0;
	sg_scene_stats st;
	sg_bounds bd;
	float want_max[3];
	uint64_t commits = 0;
	double t0 = now_ms(), t1;
	int i, started = 0, reader_started = 0, rc = -1;

	memset(&r, 0, sizeof r);
	build_box();
	cfg->cols = (int)ceil(sqrt((double)cfg->boxes));
	cfg->spacing = BOX_STEP * (float)cfg->cols + 2.0f;

	CHECK(who, sg_scene_create(NULL, &s));
	printf("sg_writers: backend %s, %d writers x %d boxes, %d locked moves each\n", sg_backend_name(),
	       cfg->writers, cfg->boxes, cfg->moves);
	if (make_root(s, &root) != 0)
		goto out;

	w = calloc((size_t)cfg->writers, sizeof *w);
	wt = calloc((size_t)cfg->writers, sizeof *wt);
	r.cap = (size_t)cfg->boxes + (size_t)cfg->writers;
	r.kids = calloc(r.cap, sizeof *r.kids);
	r.last_count = calloc((size_t)cfg->writers, sizeof *r.last_count);
	if (!w || !wt || !r.kids || !r.last_count) {
		fprintf(stderr, "sg_writers: out of memory\n");
		goto out;
	}
	r.cfg = cfg;
	r.s = s;
	r.root = root;
	r.stop = &stop;
	r.who = "reader";
	if (pthread_create(&rt, NULL, reader_main, &r) != 0) {
		fprintf(stderr, "sg_writers: cannot start the reader\n");
		goto out;
	}
	reader_started = 1;
	for (i = 0; i < cfg->writers; i++) {
		w[i].cfg = cfg;
		w[i].s = s;
		w[i].root = root;
		w[i].id = i;
		w[i].detached = i == cfg->writers - 1;
		snprintf(w[i].who, sizeof w[i].who, "writer %d", i);
		if (pthread_create(&wt[i], NULL, writer_main, &w[i]) != 0) {
			fprintf(stderr, "sg_writers: cannot start writer %d\n", i);
			break;
		}
		started++;
	}
	for (i = 0; i < started; i++)
		pthread_join(wt[i], NULL);
	atomic_store(&stop, 1);
	pthread_join(rt, NULL);
	reader_started = 0;
	t1 = now_ms();
	if (started < cfg->writers)
		goto out;

	for (i = 0; i < cfg->writers; i++) {
		if (w[i].rc != 0)
			goto out;
		commits += w[i].commits;
		if (w[i].detached)
			printf("  %s: built group %d detached (%d boxes, one transaction each), merged it under "
			       "the root (scene seq %llu just after)\n",
			       w[i].who, i, cfg->boxes, (unsigned long long)w[i].merge_seq);
		else
			printf("  %s: built group %d in place under the root (%d boxes, one transaction each)\n",
			       w[i].who, i, cfg->boxes);
		printf("    %llu commits; explicit transactions took %.3f ms on average, %.3f ms at most "
		       "(waits included)\n",
		       (unsigned long long)w[i].commits, w[i].txn_ms / (double)(w[i].commits - (uint64_t)w[i].detached),
		       w[i].txn_max_ms);
	}
	if (r.rc != 0)
		goto out;
	printf("  reader: %llu traversals in reader sections, snapshots %llu..%llu, up to %llu nodes seen; "
	       "every snapshot consistent\n",
	       (unsigned long long)r.sections, (unsigned long long)r.first_seq, (unsigned long long)r.last_seq,
	       (unsigned long long)r.max_nodes);

	if (final_state(s, root, &st, &bd) != 0)
		goto out;
	printf("  scene: %llu nodes, %llu primitives, %llu commits (seq %llu), %llu versions live after "
	       "reclamation; %.1f ms\n",
	       (unsigned long long)st.nodes, (unsigned long long)st.prims, (unsigned long long)st.commits,
	       (unsigned long long)st.seq, (unsigned long long)st.versions_live, t1 - t0);
	printf("  root bounds: min (%g, %g, %g) max (%g, %g, %g), sphere centre (%g, %g, %g) radius %g\n",
	       bd.min[0], bd.min[1], bd.min[2], bd.max[0], bd.max[1], bd.max[2], bd.center[0], bd.center[1],
	       bd.center[2], bd.radius);

	want_max[0] = cfg->spacing * (float)(cfg->writers - 1) + BOX_STEP * (float)(cfg->cols - 1) + 0.5f;
	if (cfg->boxes < cfg->cols)
		want_max[0] = cfg->spacing * (float)(cfg->writers - 1) + BOX_STEP * (float)(cfg->boxes - 1) + 0.5f;
	want_max[1] = BOX_STEP * (float)((cfg->boxes - 1) / cfg->cols) + 0.5f;
	want_max[2] = 0.5f;
	{
		uint64_t want_nodes = 1 + (uint64_t)cfg->writers * (1 + (uint64_t)cfg->boxes);
		uint64_t want_prims = (uint64_t)cfg->writers * (uint64_t)cfg->boxes;
		/* The root's creation and naming: two transactions of main's. */
		uint64_t want_commits = commits + 2;
		if (st.nodes != want_nodes || st.prims != want_prims || st.commits != want_commits) {
			fprintf(stderr,
			        "sg_writers: check failed: %llu nodes, %llu prims, %llu commits; want %llu, %llu, %llu\n",
			        (unsigned long long)st.nodes, (unsigned long long)st.prims,
			        (unsigned long long)st.commits, (unsigned long long)want_nodes,
			        (unsigned long long)want_prims, (unsigned long long)want_commits);
			goto out;
		}
		if (st.versions_live != st.nodes + st.prims || st.retired_pending != 0) {
			fprintf(stderr,
			        "sg_writers: check failed: %llu versions live, %llu retired pending after quiesce; "
			        "want %llu, 0\n",
			        (unsigned long long)st.versions_live, (unsigned long long)st.retired_pending,
			        (unsigned long long)(st.nodes + st.prims));
			goto out;
		}
	}
	if (bd.empty || !near(bd.min[0], -0.5f) || !near(bd.min[1], -0.5f) || !near(bd.min[2], -0.5f) ||
	    !near(bd.max[0], want_max[0]) || !near(bd.max[1], want_max[1]) || !near(bd.max[2], want_max[2])) {
		fprintf(stderr, "sg_writers: check failed: root bounds, want min (-0.5, -0.5, -0.5) max (%g, %g, %g)\n",
		        want_max[0], want_max[1], want_max[2]);
		goto out;
	}
	rc = 0;
out:
	if (reader_started) { /* a writer failed to start: stop the reader */
		atomic_store(&stop, 1);
		pthread_join(rt, NULL);
	}
	if (s) {
		sg_status dst = sg_scene_destroy(s);
		if (dst != SG_OK) {
			report(who, __FILE__, __LINE__, "sg_scene_destroy(s)", dst);
			rc = -1;
		}
	}
	free(w);
	free(wt);
	free(r.kids);
	free(r.last_count);
	return rc;
}

int main(int argc, char **argv)
{
	struct config cfg = {.writers = 4, .boxes = 250, .moves = 100};
	int i;
	for (i = 1; i < argc; i += 2) {
		int *dst = !strcmp(argv[i], "--writers") ? &cfg.writers
		         : !strcmp(argv[i], "--boxes")   ? &cfg.boxes
		         : !strcmp(argv[i], "--moves")   ? &cfg.moves
		                                         : NULL;
		int lo = dst == &cfg.moves ? 0 : 1, hi = dst == &cfg.writers ? 64 : 100000;
		if (!dst || i + 1 >= argc || parse_int(argv[i + 1], lo, hi, dst) != 0)
			return usage(argv[0]);
	}
	if (run(&cfg) != 0) {
		fprintf(stderr, "sg_writers: FAILED\n");
		return 1;
	}
	printf("sg_writers: OK\n");
	return 0;
}
