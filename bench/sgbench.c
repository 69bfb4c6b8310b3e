/*
 * sgbench — one configurable workload on this build's backend, reported as
 * one JSON object.  It measures; it never judges.
 *
 *   sgbench [--scenario NAME] [--leaves N] [--size WxH] [--pipes 1|2|4]
 *           [--mode serial|multistage|parallel|viewparallel] [--retained dl|vbo]
 *           [--stereo mono|anaglyph] [--writers W] [--ops LIST] [--rate R]
 *           [--seconds S] [--warmup S] [--frames F] [--no-check] [--broken]
 *           [--png PATH] [--platform osmesa|egl|egl-device[:N]|auto]
 *           [--kmin K] [--kmax K] [--reps N]
 *
 * --scenario edits: no rendering; the edit costs against list length of
 * edits.c, for K = --kmin (100) .. --kmax (100000) by tens.  Every run also reports
 * the scene's build time and the heap bytes per node after the build and
 * sg_scene_quiesce (the `scale` scenario runs it for 1k .. 1M leaves).
 *
 * Scene: the renderer issue's box hierarchy (scene_boxes.c), plus
 *   - probes: K quads in the 2D pass whose colours every checked
 *     transaction changes together; a frame showing two colours is torn;
 *   - counters: nodes whose user values writers increment in transactions;
 *     at the end the sum must equal the increments made, or updates were lost;
 *   - a dynamic group of leaves with their own primitives, for payload,
 *     topology and merge operations.
 * Writers: W threads, each doing ops from LIST (xform,material,payload,
 * topology,merge) at R ops/s (0: as fast as they can), every 8th op a
 * probe transaction and a counter increment (unless --no-check).
 * --broken makes both of those skip the transaction (test-only: proves the
 * detectors detect).
 * Pipes: P pipes, each in its own thread, tiles of one display (2: 2x1,
 * 4: 2x2).  Warm-up seconds are not counted.
 */
#include <getopt.h>
#include <malloc.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "json.h"

#include "edits.h"
#include "scene_boxes.h"
#include "sg/sg.h"

#define NPROBE 8
#define NCOUNTER 4
#define NDYN 64

enum { OP_XFORM = 1, OP_MATERIAL = 2, OP_PAYLOAD = 4, OP_TOPOLOGY = 8, OP_MERGE = 16 };

struct opts {
	const char *scenario;
	long leaves;
	int width, height, pipes;
	sg_mode mode;
	sg_retained retained;
	sg_stereo stereo;
	sg_platform platform; /* --platform (SG_PLATFORM overrides it) */
	int device;
	int writers, ops;
	double rate, seconds, warmup;
	long frames;
	int check, broken, plain;
	int same;          /* --layout same: every pipe draws the whole view */
	const char *png, *lat_out;
	const char *model; /* --model: instances of a model file replace the boxes */
	const char *samples; /* --samples: one line a second: time, RSS, versions, GL objects */
	int lods;
	int lock_bench; /* --lock-bench: time subtree lock+unlock of the root and a leaf */
	long kmin, kmax; /* --kmin, --kmax: the edits scenario's K range */
	int reps;       /* --reps: the edits scenario's calls per figure */
	const char *tags[BJ_MAX_TAGS]; /* --tag KEY=VALUE: leading fields of the record (json.h) */
	int ntags;
};

/*
 * A series of measurements, bounded: the first SAMPLES_CAP values, then a
 * uniform reservoir (Algorithm R) of that size, with the maximum kept
 * exactly.  Unbounded arrays made a 10-minute soak's RSS grow by their own
 * doublings (4 writers x 500 samples/s), which read like a leak.
 */
#define SAMPLES_CAP ((size_t)1 << 16)
struct samples { double *v; size_t n, cap; unsigned long long seen; double max; unsigned seed; };

static void push(struct samples *s, double x)
{
	if (!s->seen++ || x > s->max)
		s->max = x;
	if (s->n == SAMPLES_CAP) {
		unsigned long long j = ((unsigned long long)rand_r(&s->seed) << 31 ^ (unsigned)rand_r(&s->seed)) % s->seen;
		if (j < SAMPLES_CAP)
			s->v[j] = x;
		return;
	}
	if (s->n == s->cap) {
		size_t nc = s->cap ? s->cap * 2 : 4096;
		double *nv = realloc(s->v, nc * sizeof *nv);
		if (!nv)
			return;
		s->v = nv;
		s->cap = nc;
	}
	s->v[s->n++] = x;
}

/* Pools one series into another; the maximum stays the true one. */
static void merge(struct samples *dst, const struct samples *src)
{
	size_t k;
	for (k = 0; k < src->n; k++)
		push(dst, src->v[k]);
	if (src->seen && src->max > dst->max)
		dst->max = src->max;
}

static int cmpd(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

static double pct(struct samples *s, double p)
{
	size_t i;
	if (!s->n)
		return 0;
	if (p >= 1.0)
		return s->max;
	qsort(s->v, s->n, sizeof *s->v, cmpd);
	i = (size_t)(p * (double)(s->n - 1) + 0.5);
	return s->v[i];
}

static double now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* The whole process's CPU time: cpu_cores over the timed window, as the
 * floor reports it. */
static double cpu_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ------------------------------------------------------------- world */
static struct opts O;
static atomic_int platform_used; /* pipe 0's, as chosen (sg_pipe_platform) */
static sg_scene *S;
static struct boxes B;
static sg_node probes[NPROBE], counters[NCOUNTER], dyn_group;
static sg_node dyn_leaf[NDYN];
static sg_prim dyn_prim[NDYN], quad;
static pthread_mutex_t dyn_mtx = PTHREAD_MUTEX_INITIALIZER; /* which dyn slot is which node */
static atomic_int phase; /* 0 warm-up, 1 measuring, 2 stop */
static atomic_long increments, failures;
static atomic_ullong gl_alive0; /* pipe 0's GL objects, for --samples */
static atomic_long probe_value;

#define CHECKED(call)                                                                   \
	do {                                                                            \
		sg_status s_ = (call);                                                  \
		if (s_ != SG_OK && s_ != SG_ESTALE && s_ != SG_ENOENT) {                \
			fprintf(stderr, "sgbench: %s: %s\n", #call, sg_errmsg());       \
			atomic_fetch_add(&failures, 1);                                 \
		}                                                                       \
	} while (0)

static void probe_colour(long v, float c[4])
{
	/* Consecutive values must look far apart, or a frame torn between
	 * them would pass the pixel check. */
	c[0] = (float)(20 + (v * 37) % 200) / 255.0f;
	c[1] = (float)(20 + (v * 91 + 50) % 200) / 255.0f;
	c[2] = 0.5f;
	c[3] = 1;
}

static void set_unlit(sg_node n, const float c[4])
{
	sg_props pr;
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_LIGHTING | SG_PROP_DIFFUSE;
	memcpy(pr.diffuse, c, sizeof pr.diffuse);
	CHECKED(sg_node_set_props(S, n, &pr));
}

/* The display the pipes tile: 2x1 for 2 pipes, 2x2 for 4 (one tile each),
 * or, with --layout same, one view that every pipe draws whole. */
static int display_w(void) { return O.same ? O.width : O.width * (O.pipes >= 2 ? 2 : 1); }
static int display_h(void) { return O.same ? O.height : O.height * (O.pipes == 4 ? 2 : 1); }

static sg_prim make_quad(float h)
{
	float pos[12] = {-h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0};
	sg_prim p;
	if (sg_prim_create(S, SG_QUADS, &p) || sg_prim_set_array(S, p, SG_ATTR_POSITION, pos, 4, SG_COPY, NULL, NULL))
		return SG_NULL_PRIM;
	return p;
}

static void dyn_colours(sg_prim p, unsigned *seed)
{
	float col[36 * 4];
	int k;
	for (k = 0; k < 36 * 4; k++)
		col[k] = k % 4 == 3 ? 1.0f : 0.3f + 0.7f * (float)(rand_r(seed) % 256) / 255.0f;
	CHECKED(sg_prim_set_array(S, p, SG_ATTR_COLOR, col, 36, SG_COPY, NULL, NULL));
}

static sg_node dyn_node(int j)
{
	sg_node n;
	float t[3], sc[3] = {0.5f, 0.5f, 0.5f};
	t[0] = (float)(B.cx * 2 * (j % 8 + 0.5) / 8.0);
	t[1] = (float)(B.cy * 2 * (j / 8 + 0.5) / 8.0);
	t[2] = 0.8f;
	if (sg_node_create(S, &n))
		return SG_NULL_NODE;
	CHECKED(sg_node_set_translate(S, n, t));
	CHECKED(sg_node_set_scale(S, n, sc));
	CHECKED(sg_node_add_prim(S, n, dyn_prim[j]));
	return n;
}

static int build_world(void)
{
	int i;
	unsigned seed = 7;
	float c[4];
	if (boxes_build(S, &B, O.leaves, display_w(), display_h()))
		return -1;
	if (O.model) {
		/* Every visible leaf draws the model instead of its box: one
		 * loaded subgraph, shared by all of them (a DAG), with LOD levels
		 * made by meshoptimizer. */
		sg_model_options mo;
		sg_model_info mi;
		sg_node model;
		long k;
		sg_model_options_default(&mo);
		mo.size = 1.2f;
		mo.lod_levels = O.lods;
		if (sg_model_load(S, O.model, &mo, &model, &mi) != SG_OK) {
			fprintf(stderr, "sgbench: %s\n", sg_errmsg());
			return -1;
		}
		for (k = 0; k < B.visible; k++) {
			float rx[3] = {1, 0, 0};
			if (sg_txn_begin(S) || sg_node_remove_prim(S, B.leaf[k], B.box) ||
			    sg_node_set_rotate(S, B.leaf[k], -0.6f + 0.05f * (float)(k % 7), rx) ||
			    sg_node_add_child(S, B.leaf[k], model) || sg_txn_commit(S))
				return -1;
		}
		fprintf(stderr, "sgbench: %s: %u meshes, %u triangles (levels %u %u %u %u), %ld instances\n", O.model,
		        mi.meshes, mi.triangles, mi.lod_triangles[0], mi.lod_triangles[1], mi.lod_triangles[2],
		        mi.lod_triangles[3], B.visible);
	}
	if (O.plain) /* the renderer issue's scene alone, as the floor draws it */
		return 0;
	if (!(quad = make_quad(0.02f)).id)
		return -1;
	probe_colour(0, c);
	for (i = 0; i < NPROBE; i++) {
		float t[3] = {(float)(i + 0.5) / NPROBE, 0.95f, 0};
		if (sg_node_create(S, &probes[i]) || sg_node_set_mask(S, probes[i], SG_PASS_2D | SG_CHANNEL_BOTH) ||
		    sg_node_set_translate(S, probes[i], t) || sg_node_add_prim(S, probes[i], quad) ||
		    sg_node_add_child(S, B.root, probes[i]))
			return -1;
		set_unlit(probes[i], c);
	}
	for (i = 0; i < NCOUNTER; i++)
		if (sg_node_create(S, &counters[i]))
			return -1;
	if (sg_node_create(S, &dyn_group) || sg_node_add_child(S, B.root, dyn_group))
		return -1;
	for (i = 0; i < NDYN; i++) {
		float pos[108];
		if (sg_prim_create(S, SG_TRIANGLES, &dyn_prim[i]))
			return -1;
		/* the shared box's arrays, copied, so each can change alone */
		if (sg_prim_read_array(S, B.box, SG_ATTR_POSITION, 0, pos, 36) ||
		    sg_prim_set_array(S, dyn_prim[i], SG_ATTR_POSITION, pos, 36, SG_COPY, NULL, NULL) ||
		    sg_prim_read_array(S, B.box, SG_ATTR_NORMAL, 0, pos, 36) ||
		    sg_prim_set_array(S, dyn_prim[i], SG_ATTR_NORMAL, pos, 36, SG_COPY, NULL, NULL))
			return -1;
		dyn_colours(dyn_prim[i], &seed);
		if (!(dyn_leaf[i] = dyn_node(i)).id || sg_node_add_child(S, dyn_group, dyn_leaf[i]))
			return -1;
	}
	return 0;
}

/* ------------------------------------------------------------ writers */
struct writer { int id; struct samples lat; long ops; };

static sg_node merged[16];
static int nmerged;

static void op_probe(void)
{
	long v = atomic_fetch_add(&probe_value, 1) + 1;
	float c[4];
	int i;
	probe_colour(v, c);
	if (!O.broken)
		CHECKED(sg_txn_begin(S));
	for (i = 0; i < NPROBE; i++) {
		set_unlit(probes[i], c);
		if (O.broken && i == NPROBE / 2)
			usleep(2000); /* widen the window a broken writer leaves open */
	}
	if (!O.broken)
		CHECKED(sg_txn_commit(S));
}

static void op_counter(unsigned *seed)
{
	sg_node c = counters[rand_r(seed) % NCOUNTER];
	uint64_t v = 0;
	if (!O.broken)
		CHECKED(sg_txn_begin(S));
	CHECKED(sg_node_get_user(S, c, &v));
	if (O.broken)
		sched_yield(); /* widen the window a broken writer leaves open */
	CHECKED(sg_node_set_user(S, c, v + 1));
	if (!O.broken)
		CHECKED(sg_txn_commit(S));
	atomic_fetch_add(&increments, 1);
}

static void op_topology(unsigned *seed)
{
	int j = (int)(rand_r(seed) % NDYN);
	sg_node old, nn;
	pthread_mutex_lock(&dyn_mtx);
	CHECKED(sg_txn_begin(S));
	old = dyn_leaf[j];
	if ((nn = dyn_node(j)).id) {
		CHECKED(sg_node_destroy(S, old));
		CHECKED(sg_node_add_child(S, dyn_group, nn));
		dyn_leaf[j] = nn;
	}
	CHECKED(sg_txn_commit(S));
	pthread_mutex_unlock(&dyn_mtx);
}

static void op_merge(unsigned *seed)
{
	sg_node g, l;
	int k;
	/* A loader builds a detached subgraph outside any transaction... */
	if (sg_node_create(S, &g))
		return;
	for (k = 0; k < 4; k++) {
		float t[3] = {(float)(rand_r(seed) % 1000) * 0.001f * (float)B.cx * 2,
		              (float)(rand_r(seed) % 1000) * 0.001f * (float)B.cy * 2, 0.4f};
		if (sg_node_create(S, &l) == SG_OK) {
			CHECKED(sg_node_set_translate(S, l, t));
			CHECKED(sg_node_add_prim(S, l, B.box));
			CHECKED(sg_node_add_child(S, g, l));
		}
	}
	/* ...and merges it in one call; the oldest merge goes. */
	CHECKED(sg_node_merge(S, dyn_group, g));
	pthread_mutex_lock(&dyn_mtx);
	if (nmerged == 16) {
		sg_node kids[8], old = merged[0];
		size_t n = 0, i;
		memmove(merged, merged + 1, 15 * sizeof *merged);
		nmerged--;
		CHECKED(sg_txn_begin(S));
		CHECKED(sg_node_get_children(S, old, kids, 8, &n));
		for (i = 0; i < n && i < 8; i++)
			CHECKED(sg_node_destroy(S, kids[i]));
		CHECKED(sg_node_destroy(S, old));
		CHECKED(sg_txn_commit(S));
	}
	merged[nmerged++] = g;
	pthread_mutex_unlock(&dyn_mtx);
}

static void do_op(int op, unsigned *seed)
{
	long i = (long)(rand_r(seed) % (unsigned)(B.visible ? B.visible : 1));
	switch (op) {
	case OP_XFORM: {
		float t[3];
		memcpy(t, B.home[i], sizeof t);
		t[0] += (float)(rand_r(seed) % 100) * 0.002f;
		CHECKED(sg_node_set_translate(S, B.leaf[i], t));
		break;
	}
	case OP_MATERIAL: {
		sg_props pr;
		memset(&pr, 0, sizeof pr);
		pr.set = SG_PROP_AMBIENT | SG_PROP_DIFFUSE;
		pr.diffuse[0] = pr.ambient[0] = (float)(rand_r(seed) % 256) / 255.0f;
		pr.diffuse[1] = pr.ambient[1] = (float)(rand_r(seed) % 256) / 255.0f;
		pr.diffuse[2] = pr.ambient[2] = 0.5f;
		pr.diffuse[3] = pr.ambient[3] = 1;
		CHECKED(sg_node_set_props(S, B.leaf[i], &pr));
		break;
	}
	case OP_PAYLOAD:
		dyn_colours(dyn_prim[rand_r(seed) % NDYN], seed);
		break;
	case OP_TOPOLOGY:
		op_topology(seed);
		break;
	case OP_MERGE:
		op_merge(seed);
		break;
	}
}

static void *writer_main(void *a)
{
	struct writer *w = a;
	unsigned seed = 99u + (unsigned)w->id * 7919u;
	int kinds[5], nk = 0, k;
	long n = 0;
	double next = now();
	for (k = 0; k < 5; k++)
		if (O.ops & (1 << k))
			kinds[nk++] = 1 << k;
	while (atomic_load(&phase) < 2) {
		int op;
		double t0, t1;
		if (O.rate > 0) {
			double d = next - now();
			next += 1.0 / O.rate;
			if (d > 0) {
				struct timespec ts = {(time_t)d, (long)((d - (double)(time_t)d) * 1e9)};
				nanosleep(&ts, NULL);
			}
		}
		op = nk ? kinds[rand_r(&seed) % (unsigned)nk] : 0;
		t0 = now();
		if (O.check && n++ % 8 == 7) {
			op_probe();
			op_counter(&seed);
		} else if (op)
			do_op(op, &seed);
		t1 = now();
		if (atomic_load(&phase) == 1) { /* warm-up ops are not counted */
			push(&w->lat, (t1 - t0) * 1e6);
			w->ops++;
		}
	}
	return NULL;
}

/* -------------------------------------------------------------- pipes */
struct piper {
	int id;
	struct samples frame_ms, view_ms, render_ms, view_ns_leaf;
	long frames, torn, checked;
	sg_image img;
	sg_image probe; /* the checks' copy, kept: a copy, not an allocation, per frame */
	sg_status err;
};

static int check_probes(sg_pipe *p, sg_image *im)
{
	int i, torn_ = 0;
	const unsigned char *first = NULL;
	if (sg_pipe_read_image(p, 0, im) != SG_OK)
		return -1;
	for (i = 0; i < NPROBE; i++) {
		int x = (int)((i + 0.5) / NPROBE * im->width), y = (int)(0.05 * im->height);
		const unsigned char *px = im->rgba + 4 * ((size_t)y * im->width + x);
		if (!first)
			first = px;
		else if (abs(px[0] - first[0]) > 4 || abs(px[1] - first[1]) > 4)
			torn_ = 1;
	}
	return torn_;
}

static void *pipe_main(void *a)
{
	struct piper *pp = a;
	sg_pipe_config c;
	sg_pipe *p;
	int tx = pp->id % 2, ty = pp->id / 2;
	sg_pipe_config_default(&c, O.width, O.height);
	c.mode = O.mode;
	c.retained = O.retained;
	c.stereo = O.stereo;
	c.platform = O.platform;
	c.device = O.device;
	c.display_width = display_w();
	c.display_height = display_h();
	c.tile_x = O.same ? 0 : tx * O.width;
	c.tile_y = O.same ? 0 : ty * O.height;
	if ((pp->err = sg_pipe_create(S, &c, &p)) != SG_OK) {
		fprintf(stderr, "sgbench: pipe: %s\n", sg_errmsg());
		atomic_fetch_add(&failures, 1);
		return NULL;
	}
	if (pp->id == 0)
		atomic_store(&platform_used, (int)sg_pipe_platform(p));
	while (atomic_load(&phase) < 2) {
		int measuring = atomic_load(&phase) == 1;
		double t0 = now(), t1;
		sg_status st = sg_pipe_frame(p, B.root);
		sg_pipe_stats ps;
		t1 = now();
		if (st != SG_OK) {
			fprintf(stderr, "sgbench: frame: %s\n", sg_errmsg());
			atomic_fetch_add(&failures, 1);
			break;
		}
		if (!measuring || atomic_load(&phase) != 1)
			continue;
		sg_pipe_stats_get(p, &ps);
		if (pp->id == 0)
			atomic_store(&gl_alive0, ps.gl_alive);
		push(&pp->frame_ms, (t1 - t0) * 1e3);
		push(&pp->view_ms, (double)ps.view_ns * 1e-6);
		push(&pp->render_ms, (double)ps.render_ns * 1e-6);
		if (ps.draws)
			push(&pp->view_ns_leaf, (double)ps.view_ns / (double)ps.draws);
		pp->frames++;
		if (O.check && O.writers && ps.frames > 0) {
			int t = check_probes(p, &pp->probe);
			if (t >= 0) {
				pp->checked++;
				pp->torn += t;
			}
		}
		if (O.frames && pp->id == 0 && pp->frames >= O.frames)
			atomic_store(&phase, 2);
	}
	sg_pipe_flush(p);
	if (O.png)
		sg_pipe_read_image(p, 0, &pp->img);
	sg_pipe_destroy(p);
	return NULL;
}

/* --------------------------------------------------------------- main */
static double rss_now_mb(void)
{
	FILE *f = fopen("/proc/self/status", "r");
	char line[256];
	double kb = 0;
	if (!f)
		return 0;
	while (fgets(line, sizeof line, f))
		if (!strncmp(line, "VmRSS:", 6))
			kb = atof(line + 6);
	fclose(f);
	return kb / 1024.0;
}

/* Bytes the heap has handed out and not got back (RSS keeps the heap's
 * high-water mark, as the library's trim threshold keeps freed memory:
 * sg/pipe.h "Memory"), with the blocks of the library's arena of node
 * versions that hold one, which mallinfo does not see (sg/scene.h
 * sg_arena_stats_get).  arena_mb is what the arena has mapped, free blocks
 * included: the heap's free chunks are not in uordblks either, but it is
 * reported beside. */
static double heap_mb(void)
{
	struct mallinfo2 mi = mallinfo2();
	sg_arena_stats a;
	sg_arena_stats_get(&a);
	return ((double)mi.uordblks + (double)a.used) / 1048576.0;
}

static double arena_mb(void)
{
	sg_arena_stats a;
	sg_arena_stats_get(&a);
	return (double)a.mapped / 1048576.0;
}

static double rss_mb(void)
{
	FILE *f = fopen("/proc/self/status", "r");
	char line[256];
	double kb = 0;
	if (!f)
		return 0;
	while (fgets(line, sizeof line, f))
		if (!strncmp(line, "VmHWM:", 6))
			kb = atof(line + 6);
	fclose(f);
	return kb / 1024.0;
}

static void usage(void)
{
	fprintf(stderr,
	        "usage: sgbench [--scenario NAME] [--leaves N] [--size WxH] [--pipes 1|2|4]\n"
	        "               [--mode serial|multistage|parallel|viewparallel] [--retained dl|vbo]\n"
	        "               [--stereo mono|anaglyph] [--writers W] [--ops xform,material,payload,topology,merge]\n"
	        "               [--rate OPS_PER_S] [--seconds S] [--warmup S] [--frames F] [--no-check] [--broken]\n"
	        "               [--plain] [--layout wall|same] [--png PATH] [--lat-out PATH]\n"
	        "               [--platform osmesa|egl|egl-device[:N]|auto]\n"
	        "               [--model FILE [--lods 1-4]] [--samples FILE] [--lock-bench]\n"
	        "               [--kmin K] [--kmax K] [--reps N] [--tag KEY=VALUE]...\n"
	        "  --scenario edits: edit costs against list length K = 100 .. --kmax (edits.c)\n"
	        "  --model: each visible leaf draws the model (OBJ, PLY, STL, glTF...) instead\n"
	        "           of its box, with --lods levels of detail (default 3)\n"
	        "  --layout same: every pipe draws the whole view (default wall: tiles)\n"
	        "  --lat-out: writes the writer-latency distribution (percentile, us) for plots\n"
	        "  --tag: a field put first in the JSON record, in place of one of that name\n"
	        "  --plain: the box scene alone (no probes, counters or dynamic leaves; implies\n"
	        "           --no-check), for comparing with the hand-written floor program\n");
}

static int parse(int argc, char **argv)
{
	O.scenario = "custom";
	O.leaves = 1000;
	O.width = 800;
	O.height = 600;
	O.pipes = 1;
	O.mode = SG_MODE_MULTISTAGE;
	O.retained = SG_RETAINED_DISPLAY_LISTS;
	O.platform = SG_PLATFORM_AUTO;
	O.device = -1;
	O.ops = OP_XFORM;
	O.seconds = 2;
	O.warmup = 0.5;
	O.check = 1;
	O.lods = 3;
	O.kmin = 100;
	O.kmax = 100000;
	O.reps = 1000;
	enum { O_SCENARIO = 256, O_LEAVES, O_SIZE, O_PIPES, O_MODE, O_PLATFORM, O_RETAINED, O_STEREO, O_WRITERS,
	       O_OPS, O_RATE, O_SECONDS, O_WARMUP, O_FRAMES, O_NO_CHECK, O_PLAIN, O_BROKEN, O_PNG, O_LOCK_BENCH,
	       O_KMIN, O_KMAX, O_REPS, O_SAMPLES, O_MODEL, O_LODS, O_LAT_OUT, O_LAYOUT, O_TAG };
	static const struct option longs[] = {
		{"scenario", required_argument, NULL, O_SCENARIO}, {"leaves", required_argument, NULL, O_LEAVES},
		{"size", required_argument, NULL, O_SIZE},         {"pipes", required_argument, NULL, O_PIPES},
		{"mode", required_argument, NULL, O_MODE},         {"platform", required_argument, NULL, O_PLATFORM},
		{"retained", required_argument, NULL, O_RETAINED}, {"stereo", required_argument, NULL, O_STEREO},
		{"writers", required_argument, NULL, O_WRITERS},   {"ops", required_argument, NULL, O_OPS},
		{"rate", required_argument, NULL, O_RATE},         {"seconds", required_argument, NULL, O_SECONDS},
		{"warmup", required_argument, NULL, O_WARMUP},     {"frames", required_argument, NULL, O_FRAMES},
		{"no-check", no_argument, NULL, O_NO_CHECK},       {"plain", no_argument, NULL, O_PLAIN},
		{"broken", no_argument, NULL, O_BROKEN},           {"png", required_argument, NULL, O_PNG},
		{"lock-bench", no_argument, NULL, O_LOCK_BENCH},   {"kmin", required_argument, NULL, O_KMIN},
		{"kmax", required_argument, NULL, O_KMAX},         {"reps", required_argument, NULL, O_REPS},
		{"samples", required_argument, NULL, O_SAMPLES},   {"model", required_argument, NULL, O_MODEL},
		{"lods", required_argument, NULL, O_LODS},         {"lat-out", required_argument, NULL, O_LAT_OUT},
		{"layout", required_argument, NULL, O_LAYOUT},     {"tag", required_argument, NULL, O_TAG},
		{"help", no_argument, NULL, 'h'},                  {NULL, 0, NULL, 0},
	};
	int c, li;
	while ((c = getopt_long(argc, argv, "h", longs, &li)) != -1) {
		const char *v = optarg;
		char *end = NULL;
		switch (c) {
		case O_SCENARIO: {
			O.scenario = v;
			break;
		}
		case O_LEAVES: {
			O.leaves = strtol(v, &end, 10);
			if (*end || O.leaves < 1 || O.leaves > 20000000)
				goto bad;
			break;
		}
		case O_SIZE: {
			if (sscanf(v, "%dx%d", &O.width, &O.height) != 2 || O.width < 8 || O.height < 8 ||
			    O.width > 4096 || O.height > 4096)
				goto bad;
			break;
		}
		case O_PIPES: {
			O.pipes = atoi(v);
			if (O.pipes != 1 && O.pipes != 2 && O.pipes != 4)
				goto bad;
			break;
		}
		case O_MODE: {
			if (!strcmp(v, "serial"))
				O.mode = SG_MODE_SERIAL;
			else if (!strcmp(v, "multistage"))
				O.mode = SG_MODE_MULTISTAGE;
			else if (!strcmp(v, "parallel"))
				O.mode = SG_MODE_MULTISTAGE_PARALLEL;
			else if (!strcmp(v, "viewparallel"))
				O.mode = SG_MODE_VIEW_PARALLEL;
			else
				goto bad;
			break;
		}
		case O_PLATFORM: {
			O.device = -1;
			if (!strcmp(v, "osmesa"))
				O.platform = SG_PLATFORM_OSMESA;
			else if (!strcmp(v, "egl"))
				O.platform = SG_PLATFORM_EGL_SURFACELESS;
			else if (!strcmp(v, "egl-device"))
				O.platform = SG_PLATFORM_EGL_DEVICE;
			else if (!strncmp(v, "egl-device:", 11) && v[11] >= '0' && v[11] <= '9')
				O.platform = SG_PLATFORM_EGL_DEVICE, O.device = atoi(v + 11);
			else if (!strcmp(v, "auto"))
				O.platform = SG_PLATFORM_AUTO;
			else
				goto bad;
			break;
		}
		case O_RETAINED: {
			if (!strcmp(v, "dl"))
				O.retained = SG_RETAINED_DISPLAY_LISTS;
			else if (!strcmp(v, "vbo"))
				O.retained = SG_RETAINED_BUFFERS;
			else
				goto bad;
			break;
		}
		case O_STEREO: {
			if (!strcmp(v, "mono"))
				O.stereo = SG_STEREO_MONO;
			else if (!strcmp(v, "anaglyph"))
				O.stereo = SG_STEREO_ANAGLYPH;
			else
				goto bad;
			break;
		}
		case O_WRITERS: {
			O.writers = (int)strtol(v, &end, 10);
			if (*end || O.writers < 0 || O.writers > 64)
				goto bad;
			break;
		}
		case O_OPS: {
			char buf[256], *tok, *save;
			snprintf(buf, sizeof buf, "%s", v);
			O.ops = 0;
			for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
				if (!strcmp(tok, "xform"))
					O.ops |= OP_XFORM;
				else if (!strcmp(tok, "material"))
					O.ops |= OP_MATERIAL;
				else if (!strcmp(tok, "payload"))
					O.ops |= OP_PAYLOAD;
				else if (!strcmp(tok, "topology"))
					O.ops |= OP_TOPOLOGY;
				else if (!strcmp(tok, "merge"))
					O.ops |= OP_MERGE;
				else
					goto bad;
			}
			break;
		}
		case O_RATE: {
			O.rate = strtod(v, &end);
			if (*end || O.rate < 0)
				goto bad;
			break;
		}
		case O_SECONDS: {
			O.seconds = strtod(v, &end);
			if (*end || O.seconds <= 0 || O.seconds > 3600)
				goto bad;
			break;
		}
		case O_WARMUP: {
			O.warmup = strtod(v, &end);
			if (*end || O.warmup < 0 || O.warmup > 600)
				goto bad;
			break;
		}
		case O_FRAMES: {
			O.frames = strtol(v, &end, 10);
			if (*end || O.frames < 1)
				goto bad;
			break;
		}
		case O_NO_CHECK: {
			O.check = 0;
			break;
		}
		case O_PLAIN: {
			O.plain = 1;
			O.check = 0;
			break;
		}
		case O_BROKEN: {
			O.broken = 1;
			break;
		}
		case O_PNG: {
			O.png = v;
			break;
		}
		case O_LOCK_BENCH: {
			O.lock_bench = 1;
			break;
		}
		case O_KMIN: {
			O.kmin = strtol(v, &end, 10);
			if (*end || O.kmin < 1)
				goto bad;
			break;
		}
		case O_KMAX: {
			O.kmax = strtol(v, &end, 10);
			if (*end || O.kmax < 1)
				goto bad;
			break;
		}
		case O_REPS: {
			O.reps = (int)strtol(v, &end, 10);
			if (*end || O.reps < 1)
				goto bad;
			break;
		}
		case O_SAMPLES: {
			O.samples = v;
			break;
		}
		case O_MODEL: {
			O.model = v;
			break;
		}
		case O_LODS: {
			O.lods = (int)strtol(v, &end, 10);
			if (*end || O.lods < 1 || O.lods > SG_MODEL_MAX_LODS)
				goto bad;
			break;
		}
		case O_LAT_OUT: {
			O.lat_out = v;
			break;
		}
		case O_LAYOUT: {
			if (!strcmp(v, "wall"))
				O.same = 0;
			else if (!strcmp(v, "same"))
				O.same = 1;
			else
				goto bad;
			break;
		}
		case O_TAG:
			if (bj_tag_add(O.tags, &O.ntags, v))
				goto bad;
			break;
		case 'h':
			usage();
			exit(0);
		default:
			usage();
			return -1;
		}
		continue;
	bad:
		fprintf(stderr, "sgbench: bad value for --%s: %s\n", longs[li].name, v);
		return -1;
	}
	if (optind < argc) {
		fprintf(stderr, "sgbench: unexpected argument %s\n", argv[optind]);
		usage();
		return -1;
	}
	return 0;
}

int main(int argc, char **argv)
{
	pthread_t pt[4], *wt;
	struct piper pp[4];
	struct writer *wr;
	struct samples fm = {0}, vm = {0}, rm = {0}, vl = {0}, wl = {0}, lock_root = {0}, lock_leaf = {0};
	double t0, t1, elapsed, cpu0, cpu1;
	long frames = 0, tornf = 0, checkedf = 0, wops = 0;
	uint64_t total = 0;
	int i, tty = isatty(2);
	FILE *samples_f = NULL;
	double next_sample = 0, heap0, arena0, build_s, node_bytes, arena_bytes;
	static const char *const mode_name[] = {"serial", "multistage", "parallel", "viewparallel"};
	sg_scene_stats ss;
	struct bj j;

	if (parse(argc, argv))
		return 2;
	if (!strcmp(O.scenario, "edits"))
		return edits_run(O.kmin, O.kmax, O.reps, O.tags, O.ntags);
	heap0 = heap_mb();
	arena0 = arena_mb();
	build_s = now();
	if (sg_scene_create(NULL, &S) != SG_OK || build_world()) {
		fprintf(stderr, "sgbench: cannot build the scene%s%s\n", O.model ? " with " : "", O.model ? O.model : "");
		return 1;
	}
	build_s = now() - build_s;
	sg_scene_quiesce(S);
	sg_scene_stats_get(S, &ss);
	/* The scene's heap after its old versions are gone, per live node. */
	node_bytes = ss.nodes ? (heap_mb() - heap0) * 1048576.0 / (double)ss.nodes : 0;
	arena_bytes = ss.nodes ? (arena_mb() - arena0) * 1048576.0 / (double)ss.nodes : 0;
	memset(pp, 0, sizeof pp);
	wr = calloc((size_t)O.writers + 1, sizeof *wr);
	wt = calloc((size_t)O.writers + 1, sizeof *wt);
	for (i = 0; i < O.pipes; i++) {
		pp[i].id = i;
		pthread_create(&pt[i], NULL, pipe_main, &pp[i]);
	}
	for (i = 0; i < O.writers; i++) {
		wr[i].id = i;
		pthread_create(&wt[i], NULL, writer_main, &wr[i]);
	}
	usleep((useconds_t)(O.warmup * 1e6));
	t0 = now();
	cpu0 = cpu_s();
	atomic_store(&phase, 1);
	if (O.samples && !(samples_f = fopen(O.samples, "w"))) {
		fprintf(stderr, "sgbench: cannot write %s\n", O.samples);
		atomic_fetch_add(&failures, 1);
	}
	if (samples_f)
		fprintf(samples_f, "# seconds rss_mb versions_live retired_pending gl_alive_pipe0 frames_pipe0 heap_in_use_mb\n");
	while (atomic_load(&phase) == 1) {
		double el = now() - t0;
		if (samples_f && el >= next_sample) {
			sg_scene_stats st;
			sg_scene_stats_get(S, &st);
			fprintf(samples_f, "%.1f %.1f %llu %llu %llu %ld %.1f\n", el, rss_now_mb(),
			        (unsigned long long)st.versions_live, (unsigned long long)st.retired_pending,
			        (unsigned long long)atomic_load(&gl_alive0), pp[0].frames, heap_mb());
			fflush(samples_f);
			next_sample += 1.0;
		}
		if (!O.frames && el >= O.seconds)
			break;
		if (O.frames && el > 600)
			break;
		if (tty) {
			fprintf(stderr, "\r%s: %.1f s, %ld frames, %.1f frames/s   ", O.scenario, el, pp[0].frames,
			        el > 0 ? (double)pp[0].frames / el : 0.0);
		}
		if (O.lock_bench) {
			/* Subtree lock and unlock of the whole scene and of one leaf,
			 * while pipes render and writers write: the cost must not
			 * depend on the subtree's size (sg/lock.h). */
			int k;
			for (k = 0; k < 10; k++) {
				double a = now();
				/* The box hierarchy (every leaf), not the root: the probe
				 * transactions under the root must not meet the lock. */
				if (sg_subtree_lock(S, B.top) == SG_OK)
					sg_subtree_unlock(S, B.top);
				push(&lock_root, (now() - a) * 1e6);
				a = now();
				if (sg_subtree_lock(S, B.leaf[k % (B.n ? B.n : 1)]) == SG_OK)
					sg_subtree_unlock(S, B.leaf[k % (B.n ? B.n : 1)]);
				push(&lock_leaf, (now() - a) * 1e6);
				usleep(10000);
			}
		} else
			usleep(100000);
	}
	atomic_store(&phase, 2);
	t1 = now();
	cpu1 = cpu_s();
	if (samples_f)
		fclose(samples_f);
	if (tty)
		fprintf(stderr, "\r%60s\r", "");
	for (i = 0; i < O.writers; i++)
		pthread_join(wt[i], NULL);
	for (i = 0; i < O.pipes; i++)
		pthread_join(pt[i], NULL);
	elapsed = t1 - t0;

	for (i = 0; i < O.pipes; i++) {
		size_t k;
		frames += pp[i].frames;
		tornf += pp[i].torn;
		checkedf += pp[i].checked;
		(void)k;
		merge(&fm, &pp[i].frame_ms);
		merge(&vm, &pp[i].view_ms);
		merge(&rm, &pp[i].render_ms);
		merge(&vl, &pp[i].view_ns_leaf);
	}
	for (i = 0; i < O.writers; i++) {
		wops += wr[i].ops;
		merge(&wl, &wr[i].lat);
	}
	if (O.lat_out && wl.n) {
		FILE *f = fopen(O.lat_out, "w");
		if (!f) {
			fprintf(stderr, "sgbench: cannot write %s\n", O.lat_out);
			atomic_fetch_add(&failures, 1);
		} else {
			int q;
			for (q = 0; q <= 1000; q++)
				fprintf(f, "%.4f %.3f\n", q / 10.0, pct(&wl, q / 1000.0));
			fclose(f);
		}
	}
	for (i = 0; i < NCOUNTER && !O.plain; i++) {
		uint64_t v = 0;
		sg_node_get_user(S, counters[i], &v);
		total += v;
	}
	if (O.png && pp[0].img.rgba) {
		sg_image wall = {0};
		int dw = display_w(), dh = display_h();
		if (sg_image_alloc(&wall, dw, dh) == SG_OK) {
			for (i = 0; i < (O.same ? 1 : O.pipes); i++)
				if (pp[i].img.rgba)
					sg_image_blit(&wall, (i % 2) * O.width, (i / 2) * O.height, &pp[i].img);
			if (sg_image_write_png(&wall, O.png) != SG_OK) {
				fprintf(stderr, "sgbench: cannot write %s: %s\n", O.png, sg_errmsg());
				atomic_fetch_add(&failures, 1);
			}
			sg_image_free(&wall);
		}
	}
	for (i = 0; i < O.pipes; i++) {
		sg_image_free(&pp[i].img);
		sg_image_free(&pp[i].probe);
		free(pp[i].frame_ms.v);
		free(pp[i].view_ms.v);
		free(pp[i].render_ms.v);
		free(pp[i].view_ns_leaf.v);
	}
	for (i = 0; i < O.writers; i++)
		free(wr[i].lat.v);
	sg_scene_stats_get(S, &ss);

	bj_begin(&j, stdout, O.tags, O.ntags);
	bj_str(&j, "backend", sg_backend_name());
	bj_str(&j, "platform", sg_platform_name((sg_platform)atomic_load(&platform_used)));
	bj_str(&j, "scenario", O.scenario);
	bj_int(&j, "leaves", O.leaves);
	bj_int(&j, "visible", B.visible);
	bj_int(&j, "width", O.width);
	bj_int(&j, "height", O.height);
	bj_int(&j, "pipes", O.pipes);
	bj_str(&j, "layout", O.same ? "same" : "wall");
	bj_int(&j, "writers", O.writers);
	bj_str(&j, "mode", mode_name[O.mode]);
	bj_str(&j, "retained", O.retained ? "vbo" : "dl");
	bj_str(&j, "stereo", O.stereo ? "anaglyph" : "mono");
	bj_num(&j, "rate", O.rate);
	bj_num(&j, "seconds", elapsed);
	bj_int(&j, "frames", frames);
	bj_num(&j, "fps", (double)frames / O.pipes / elapsed);
	bj_num(&j, "fps_aggregate", (double)frames / elapsed);
	bj_num(&j, "cpu_cores", (cpu1 - cpu0) / elapsed);
	bj_num(&j, "frame_ms_p50", pct(&fm, 0.5));
	bj_num(&j, "frame_ms_p99", pct(&fm, 0.99));
	bj_num(&j, "view_ms_p50", pct(&vm, 0.5));
	bj_num(&j, "render_ms_p50", pct(&rm, 0.5));
	bj_num(&j, "view_ns_per_leaf_p50", pct(&vl, 0.5));
	bj_num(&j, "write_us_p50", pct(&wl, 0.5));
	bj_num(&j, "write_us_p99", pct(&wl, 0.99));
	bj_num(&j, "write_us_max", pct(&wl, 1.0));
	bj_num(&j, "writes_per_s", (double)wops / elapsed);
	bj_int(&j, "torn_frames", tornf);
	bj_int(&j, "checked_frames", checkedf);
	bj_int(&j, "lost_updates", (long long)atomic_load(&increments) - (long long)total);
	bj_num(&j, "lock_root_us_p50", pct(&lock_root, 0.5));
	bj_num(&j, "lock_leaf_us_p50", pct(&lock_leaf, 0.5));
	bj_str(&j, "model", O.model ? O.model : "");
	bj_num(&j, "rss_mb", rss_mb());
	bj_int(&j, "versions_live", (long long)ss.versions_live);
	bj_num(&j, "build_s", build_s);
	bj_int(&j, "nodes", (long long)ss.nodes);
	bj_num(&j, "heap_bytes_per_node", node_bytes);
	bj_num(&j, "arena_mapped_bytes_per_node", arena_bytes);
	bj_int(&j, "failures", (long)atomic_load(&failures));
	bj_end(&j);
	boxes_free(&B);
	sg_scene_destroy(S);
	free(wr);
	free(wt);
	free(fm.v);
	free(vm.v);
	free(rm.v);
	free(vl.v);
	free(wl.v);
	free(lock_root.v);
	free(lock_leaf.v);
	return atomic_load(&failures) ? 1 : 0;
}
