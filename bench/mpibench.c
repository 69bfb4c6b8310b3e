/*
 * mpibench.c — scale-out: the benchmark scene (scene_boxes.h, the floor's)
 * on a wall of tiles, either as pipe threads of one process or as MPI
 * ranks with one replica each (sg/cluster.h), while writers move leaves.
 *
 *   mpibench --how threads|ranks --tiles C R [--size WxH] [--leaves N]
 *            [--frames F] [--writers K] [--rate OPS] [--png PATH]
 *            [--spin-us US]   (sg_cluster_config.spin_us; -1: no spinning)
 *            [--idle-us US]   (sg_cluster_config.idle_us: the idle replication thread's poll)
 *            [--latency L]    (sg_wall_config.latency: collectives L frames behind)
 *            [--gather 0|1]   (sg_wall_config.gather: the wall image on rank 0; default 1)
 *
 * With --how ranks it runs under mpirun, one rank per tile (C*R ranks), and
 * writer thread i runs on rank i % ranks.  Rank 0 (or the process) prints
 * one JSON line:
 *   fps_aggregate     tiles * frames / seconds (every tile is a pipe);
 *   frame_ms_p50      one wall frame, sync to gather;
 *   swap_ms_mean      waiting at the swap barrier (ranks);
 *   render_ms_mean    rank 0's tiles, snapshot agreed to every tile done;
 *   gather_ms_mean    assembling the wall image on rank 0;
 *   sync_ms_mean      agreeing on the frame's snapshot (ranks);
 *   repl_latency_ms   origin's commit to a replica's apply, mean and max
 *                     over every apply on every rank (one host's clock);
 *   cs_bytes_per_frame  change-set bytes sent by all ranks per frame;
 *   writes_per_s      transactions committed by all writers.
 *   cpu_cores         CPU time of every process (all threads) over the
 *                     timed window, divided by it: cores kept busy;
 *   poll_cores        the part of it the frames' waits spent polling.
 * It measures; it asserts nothing about speed.
 */
#include <getopt.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <mpi.h>

#include "json.h"
#include "scene_boxes.h"
#include "sg/cluster.h"
#include "sg/sg.h"

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* This process's CPU time, every thread's (llvmpipe's included). */
static double cpu_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

struct opts {
	int ranks_mode, cols, rows, w, h, frames, writers;
	long leaves;
	double rate;
	const char *png;
	int spin_us; /* sg_cluster_config.spin_us (0: the default) */
	int idle_us; /* sg_cluster_config.idle_us (0: the default) */
	int latency; /* sg_wall_config.latency */
	int gather;  /* sg_wall_config.gather */
	const char *tags[BJ_MAX_TAGS]; /* --tag KEY=VALUE: leading fields of the record (json.h) */
	int ntags;
};

struct writer {
	sg_scene *s;
	const sg_node *leaf;
	const float (*home)[3];
	long n;
	double rate;
	int id;
	atomic_int stop;
	long commits;
};

static void *writer_main(void *arg)
{
	struct writer *w = arg;
	unsigned seed = 1234u + (unsigned)w->id;
	double next = now_s();
	while (!atomic_load(&w->stop)) {
		long i = rand_r(&seed) % w->n;
		float t[3] = {w->home[i][0], w->home[i][1], w->home[i][2] + 0.1f * (float)(rand_r(&seed) % 3)};
		if (sg_node_set_translate(w->s, w->leaf[i], t) != SG_OK) {
			fprintf(stderr, "mpibench: writer %d: %s\n", w->id, sg_errmsg());
			break;
		}
		w->commits++;
		next += 1.0 / w->rate;
		{
			double d = next - now_s();
			if (d > 0)
				usleep((useconds_t)(d * 1e6));
		}
	}
	return NULL;
}

static int cmp_d(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return x < y ? -1 : x > y;
}

/* A whole number in [lo, hi]; 0, or -1 when v is not one. */
static int whole(const char *v, long lo, long hi, long *out)
{
	char *end;
	long x = strtol(v, &end, 10);
	if (!*v || *end || x < lo || x > hi)
		return -1;
	*out = x;
	return 0;
}

static int parse(int argc, char **argv, struct opts *o)
{
	enum { O_HOW = 256, O_TILES, O_SIZE, O_LEAVES, O_FRAMES, O_WRITERS, O_RATE, O_PNG, O_SPIN, O_IDLE,
	       O_GATHER, O_LATENCY, O_TAG };
	static const struct option longs[] = {
		{"how", required_argument, NULL, O_HOW},        {"tiles", required_argument, NULL, O_TILES},
		{"size", required_argument, NULL, O_SIZE},      {"leaves", required_argument, NULL, O_LEAVES},
		{"frames", required_argument, NULL, O_FRAMES},  {"writers", required_argument, NULL, O_WRITERS},
		{"rate", required_argument, NULL, O_RATE},      {"png", required_argument, NULL, O_PNG},
		{"spin-us", required_argument, NULL, O_SPIN},   {"idle-us", required_argument, NULL, O_IDLE},
		{"gather", required_argument, NULL, O_GATHER},  {"latency", required_argument, NULL, O_LATENCY},
		{"tag", required_argument, NULL, O_TAG},        {NULL, 0, NULL, 0},
	};
	int c;
	long x;
	char *end;
	*o = (struct opts){0, 2, 1, 400, 300, 60, 0, 10000, 200, NULL, 0, 0, 0, 1, {0}, 0};
	/* "+": no permutation, so that --tiles can take its second value. */
	while ((c = getopt_long(argc, argv, "+", longs, NULL)) != -1) {
		switch (c) {
		case O_HOW:
			o->ranks_mode = !strcmp(optarg, "ranks");
			if (!o->ranks_mode && strcmp(optarg, "threads"))
				return -1;
			break;
		case O_TILES: /* --tiles C R */
			if (whole(optarg, 1, 64, &x) || optind >= argc)
				return -1;
			o->cols = (int)x;
			if (whole(argv[optind++], 1, 64, &x))
				return -1;
			o->rows = (int)x;
			break;
		case O_SIZE:
			if (sscanf(optarg, "%dx%d", &o->w, &o->h) != 2 || o->w < 1 || o->h < 1)
				return -1;
			break;
		case O_LEAVES:
			if (whole(optarg, 1, 10000000, &o->leaves))
				return -1;
			break;
		case O_RATE:
			o->rate = strtod(optarg, &end);
			if (*end || !(o->rate > 0))
				return -1;
			break;
		case O_PNG:
			o->png = optarg;
			break;
		case O_TAG:
			if (bj_tag_add(o->tags, &o->ntags, optarg))
				return -1;
			break;
		case O_FRAMES:
		case O_WRITERS:
		case O_SPIN:
		case O_IDLE:
		case O_GATHER:
		case O_LATENCY:
			if (whole(optarg, c == O_FRAMES ? 1 : 0, 1000000, &x))
				return -1;
			*(c == O_FRAMES    ? &o->frames
			  : c == O_WRITERS ? &o->writers
			  : c == O_SPIN    ? &o->spin_us
			  : c == O_IDLE    ? &o->idle_us
			  : c == O_GATHER  ? &o->gather
			                   : &o->latency) = (int)x;
			break;
		default:
			return -1;
		}
	}
	return optind < argc ? -1 : 0;
}

#define TRY(x)                                                                                  \
	do {                                                                                    \
		sg_status st_ = (x);                                                            \
		if (st_ != SG_OK) {                                                             \
			fprintf(stderr, "mpibench: rank %d: %s: %s\n", rank, #x, sg_errmsg());    \
			if (cl)                                                                 \
				MPI_Abort(MPI_COMM_WORLD, 1);                                   \
			return 1;                                                               \
		}                                                                               \
	} while (0)

int main(int argc, char **argv)
{
	struct opts o;
	struct bj j;
	sg_cluster *cl = NULL;
	sg_scene *s;
	struct boxes b;
	sg_wall_config wc;
	sg_wall *w;
	sg_wall_stats ws;
	struct writer *wr = NULL;
	pthread_t *th = NULL;
	double *ms, t0, secs, render_ns = 0, gather_ns = 0, cpu0, cpu = 0, poll = 0;
	int rank = 0, size = 1, f, i, mine = 0;
	long commits = 0;
	uint64_t root = 0;

	if (parse(argc, argv, &o)) {
		fprintf(stderr, "usage: mpibench --how threads|ranks --tiles C R [--size WxH] [--leaves N] "
		                "[--frames F] [--writers K] [--rate OPS] [--png PATH] [--spin-us US] [--idle-us US] [--latency L] [--gather 0|1] [--tag KEY=VALUE]...\n");
		return 2;
	}
	setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
	if (o.ranks_mode) {
		sg_cluster_config cc;
		sg_cluster_config_default(&cc);
		if (o.spin_us)
			cc.spin_us = o.spin_us;
		if (o.idle_us)
			cc.idle_us = o.idle_us;
		TRY(sg_cluster_create(&argc, &argv, &cc, &cl));
		rank = sg_cluster_rank(cl);
		size = sg_cluster_size(cl);
	}
	TRY(sg_scene_create(NULL, &s));
	if (cl)
		TRY(sg_cluster_attach(cl, s));
	memset(&b, 0, sizeof b);
	/* Every rank needs the leaves' handles (writers run anywhere): rank 0
	 * builds, the rest learn the handles (equal on every replica). */
	if (rank == 0 && boxes_build(s, &b, o.leaves, o.w * o.cols, o.h * o.rows) != 0) {
		fprintf(stderr, "mpibench: building the scene failed: %s\n", sg_errmsg());
		return 1;
	}
	if (cl) {
		if (rank != 0) {
			b.n = o.leaves;
			b.leaf = calloc((size_t)b.n, sizeof *b.leaf);
			b.home = calloc((size_t)b.n, sizeof *b.home);
		}
		root = b.root.id;
		MPI_Bcast(&root, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
		MPI_Bcast(b.leaf, (int)b.n, MPI_UINT64_T, 0, MPI_COMM_WORLD);
		MPI_Bcast(b.home, (int)b.n * 3, MPI_FLOAT, 0, MPI_COMM_WORLD);
		b.root.id = root;
		TRY(sg_cluster_sync(cl));
	}
	sg_wall_config_default(&wc, o.cols, o.rows, o.w, o.h);
	wc.pipe.mode = SG_MODE_MULTISTAGE;
	wc.cluster = cl;
	wc.latency = o.latency;
	wc.gather = o.gather;
	TRY(sg_wall_create(s, &wc, &w));
	for (f = 0; f < 3; f++) /* warm-up: shaders, caches */
		TRY(sg_wall_frame(w, b.root));
	if (o.writers) {
		wr = calloc((size_t)o.writers, sizeof *wr);
		th = calloc((size_t)o.writers, sizeof *th);
		for (i = 0; i < o.writers; i++) {
			if (i % size != rank)
				continue;
			wr[i] = (struct writer){s, b.leaf, (const float(*)[3])b.home, b.n, o.rate, i, 0, 0};
			pthread_create(&th[i], NULL, writer_main, &wr[i]);
			mine++;
		}
	}
	ms = calloc((size_t)o.frames, sizeof *ms);
	if (cl) { /* the build's replication is not the timed window's */
		TRY(sg_cluster_stats_reset(cl));
		MPI_Barrier(MPI_COMM_WORLD);
	}
	t0 = now_s();
	cpu0 = cpu_s();
	{
		sg_wall_stats w0;
		TRY(sg_wall_stats_get(w, &w0));
		for (f = 0; f < o.frames; f++) {
			double a = now_s();
			sg_wall_stats fs;
			TRY(sg_wall_frame(w, b.root));
			ms[f] = (now_s() - a) * 1e3;
			TRY(sg_wall_stats_get(w, &fs));
			render_ns += (double)fs.render_ns;
			gather_ns += (double)fs.gather_ns;
		}
		TRY(sg_wall_flush(w)); /* latency L: the last frames' swaps, inside the window */
		secs = now_s() - t0;
		cpu = cpu_s() - cpu0;
		TRY(sg_wall_stats_get(w, &ws));
		ws.swap_ns_total -= w0.swap_ns_total;
		ws.sync_ns_total -= w0.sync_ns_total;
	}
	for (i = 0; o.writers && i < o.writers; i++)
		if (i % size == rank) {
			atomic_store(&wr[i].stop, 1);
			pthread_join(th[i], NULL);
			commits += wr[i].commits;
		}
	(void)mine;
	if (o.png && rank == 0) {
		sg_image im = {0};
		if (sg_wall_read_image(w, &im) == SG_OK) {
			sg_image_write_png(&im, o.png);
			sg_image_free(&im);
		}
	}
	{
		double lat_sum = 0, lat_max = 0, bytes = 0, applied = 0, all_commits = (double)commits;
		if (cl) {
			sg_cluster_stats cs;
			double mine_v[6], sum_v[6], mx;
			TRY(sg_cluster_sync(cl));
			TRY(sg_cluster_stats_get(cl, &cs));
			mine_v[0] = (double)cs.latency_ns_sum;
			mine_v[1] = (double)cs.applied;
			mine_v[2] = (double)cs.bytes_sent;
			mine_v[3] = (double)commits;
			mine_v[4] = cpu;
			mine_v[5] = (double)cs.frame_wait_cpu_ns * 1e-9;
			mx = (double)cs.latency_ns_max;
			MPI_Reduce(mine_v, sum_v, 6, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
			MPI_Reduce(&mx, &lat_max, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
			lat_sum = sum_v[0];
			applied = sum_v[1];
			bytes = sum_v[2];
			all_commits = sum_v[3];
			cpu = sum_v[4];
			poll = sum_v[5];
		}
		if (rank == 0) {
			qsort(ms, (size_t)o.frames, sizeof *ms, cmp_d);
			bj_begin(&j, stdout, o.tags, o.ntags);
			bj_str(&j, "program", "mpibench");
			bj_str(&j, "backend", sg_backend_name());
			bj_str(&j, "how", o.ranks_mode ? "ranks" : "threads");
			bj_int(&j, "pipes", o.cols * o.rows);
			bj_int(&j, "ranks", size);
			bj_int(&j, "leaves", o.leaves);
			bj_int(&j, "width", o.w);
			bj_int(&j, "height", o.h);
			bj_int(&j, "frames", o.frames);
			bj_num(&j, "seconds", secs);
			bj_num(&j, "fps_aggregate", o.cols * o.rows * o.frames / secs);
			bj_num(&j, "frame_ms_p50", ms[o.frames / 2]);
			bj_num(&j, "swap_ms_mean", ws.swap_ns_total / 1e6 / o.frames);
			bj_num(&j, "sync_ms_mean", ws.sync_ns_total / 1e6 / o.frames);
			bj_num(&j, "render_ms_mean", render_ns / 1e6 / o.frames);
			bj_num(&j, "gather_ms_mean", gather_ns / 1e6 / o.frames);
			bj_int(&j, "writers", o.writers);
			bj_num(&j, "writes_per_s", all_commits / secs);
			bj_num(&j, "repl_latency_ms_mean", applied ? lat_sum / applied / 1e6 : 0);
			bj_num(&j, "repl_latency_ms_max", lat_max / 1e6);
			bj_num(&j, "cs_bytes_per_frame", bytes / o.frames);
			bj_num(&j, "cpu_cores", cpu / secs);
			bj_num(&j, "poll_cores", poll / secs);
			bj_end(&j);
		}
	}
	free(ms);
	free(wr);
	free(th);
	TRY(sg_wall_destroy(w));
	if (cl)
		TRY(sg_cluster_destroy(cl));
	if (rank == 0)
		boxes_free(&b);
	else {
		free(b.leaf);
		free(b.home);
	}
	TRY(sg_scene_destroy(s));
	return 0;
}
