/*
 * test_cluster.c — the MPI module under mpirun (tests/mpi/run.sh starts it).
 * One program, one case per run (argv[1]); every rank checks what it can
 * and a failed check ends the job with exit status 1.
 *
 *   wall      a 2x2 wall on the ranks is pixel-identical to the same wall
 *             drawn by threads of one process (rank 0, on its replica);
 *   writers   writer threads on every rank commit transactions; every
 *             replica ends equal (digests), with every rank's objects,
 *             and a handle made on one rank names the object on the others;
 *   torn      writers on two ranks change the scene while the wall renders:
 *             no frame shows different versions on different tiles, and
 *             every rank drew the same snapshot;
 *   timeout   rank 1 never comes to the frame: rank 0's frame answers
 *             SG_ETIMEDOUT within the stated bound (then the job is ended);
 *   diverge   rank 1's replica is changed behind the cluster's back: the
 *             next change set does not apply there, and the frame after it
 *             reports SG_EREMOTE on every rank;
 *   die       rank 1 exits: the launcher ends the job (no hang).
 */
#include <mpi.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "repl.h"
#include "sg/cluster.h"
#include "sg/sg.h"

static int rank_, size_;

#define CHECK(c, ...)                                                                          \
	do {                                                                                   \
		if (!(c)) {                                                                    \
			fprintf(stderr, "rank %d: %s:%d: check failed: %s: ", rank_, __FILE__, \
			        __LINE__, #c);                                                 \
			fprintf(stderr, __VA_ARGS__);                                          \
			fprintf(stderr, " (sg_errmsg: %s)\n", sg_errmsg());                    \
			MPI_Abort(MPI_COMM_WORLD, 1);                                          \
		}                                                                              \
	} while (0)
#define OK(call) CHECK((call) == SG_OK, "%s", #call)

static const float boxp[] = {-.5f, -.5f, 0, .5f, -.5f, 0, .5f, .5f, 0, -.5f, .5f, 0};

static sg_node build(sg_scene *s)
{
	sg_node root, n;
	sg_prim p;
	sg_camera3d cam;
	int x, y;
	OK(sg_txn_begin(s));
	OK(sg_node_create(s, &root));
	memset(&cam, 0, sizeof cam);
	cam.eye[2] = 10;
	cam.up[1] = 1;
	cam.fovy_deg = 45;
	cam.znear = 0.1f;
	cam.zfar = 100;
	OK(sg_node_set_camera3d(s, root, &cam));
	for (y = -2; y <= 2; y++)
		for (x = -3; x <= 3; x++) {
			float t[3] = {x * 1.4f, y * 1.4f, 0}, col[16];
			int k;
			sg_props pr = {.set = SG_PROP_DIFFUSE, .diffuse = {(x + 3) / 6.0f, (y + 2) / 4.0f, .6f, 1}};
			for (k = 0; k < 4; k++) {
				col[k * 4] = pr.diffuse[0];
				col[k * 4 + 1] = pr.diffuse[1];
				col[k * 4 + 2] = .6f;
				col[k * 4 + 3] = 1;
			}
			OK(sg_node_create(s, &n));
			OK(sg_node_set_translate(s, n, t));
			OK(sg_node_set_props(s, n, &pr));
			OK(sg_prim_create(s, SG_QUADS, &p));
			OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, boxp, 4, SG_COPY, NULL, NULL));
			OK(sg_prim_set_array(s, p, SG_ATTR_COLOR, col, 4, SG_COPY, NULL, NULL));
			OK(sg_node_add_prim(s, n, p));
			OK(sg_node_add_child(s, root, n));
		}
	OK(sg_txn_commit(s));
	return root;
}

/* Rank 0 builds; every rank learns the root's handle (equal everywhere). */
static sg_node shared_root(sg_cluster *cl, sg_scene *s)
{
	sg_node root = {0};
	if (rank_ == 0)
		root = build(s);
	MPI_Bcast(&root.id, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
	OK(sg_cluster_sync(cl));
	return root;
}

/* nokeep: rank 1 attaches with every pin taken, so that it has no keep
 * pin and every frame must sync: a pipelined wall then drops the
 * agreements it has in flight, every frame, on every rank (the path must
 * keep the ranks' collectives matched and every tile on one version); the
 * pins come back after. */
static void setup_ex(int *argc, char ***argv, int timeout_ms, int nokeep, sg_cluster **cl, sg_scene **s)
{
	sg_cluster_config cc;
	int pins[SGI_MAX_PINS], n = 0;
	sg_cluster_config_default(&cc);
	if (timeout_ms)
		cc.timeout_ms = timeout_ms;
	OK(sg_cluster_create(argc, argv, &cc, cl));
	rank_ = sg_cluster_rank(*cl);
	size_ = sg_cluster_size(*cl);
	OK(sg_scene_create(NULL, s));
	if (nokeep && rank_ == 1)
		while (n < SGI_MAX_PINS && sgi_pin_acquire(*s, &pins[n]) == SG_OK)
			n++;
	OK(sg_cluster_attach(*cl, *s));
	while (n > 0)
		sgi_pin_release(*s, pins[--n]);
}

static void setup(int *argc, char ***argv, int timeout_ms, sg_cluster **cl, sg_scene **s)
{
	setup_ex(argc, argv, timeout_ms, 0, cl, s);
}

static void teardown(sg_cluster *cl, sg_scene *s)
{
	OK(sg_cluster_destroy(cl));
	OK(sg_scene_destroy(s));
}

/* ---------------------------------------------------------------- wall */
/* latency L: the wall image trails L frames; a flush brings the last one. */
static int case_wall(int argc, char **argv, int latency)
{
	sg_cluster *cl;
	sg_scene *s;
	sg_node root;
	sg_wall_config wc;
	sg_wall *w, *local;
	sg_image a = {0}, b = {0};
	sg_wall_stats ws;
	int k;
	setup(&argc, &argv, 0, &cl, &s);
	root = shared_root(cl, s);
	sg_wall_config_default(&wc, 2, 2, 120, 90);
	wc.cluster = cl;
	wc.latency = latency;
	OK(sg_wall_create(s, &wc, &w));
	{ /* a pipelined wall is its cluster's only one */
		sg_wall_config w2 = wc;
		sg_wall *x = NULL;
		w2.latency = latency ? 0 : 1;
		CHECK(sg_wall_create(s, &w2, &x) == SG_EBUSY && !x, "a second wall (latency %d) beside one with latency %d",
		      w2.latency, latency);
		if (!latency) { /* two lockstep walls may share a cluster */
			w2.latency = 0;
			OK(sg_wall_create(s, &w2, &x));
			OK(sg_wall_frame(x, root));
			OK(sg_wall_destroy(x));
		}
	}
	for (k = 0; k < latency; k++) {
		OK(sg_wall_frame(w, root));
		CHECK(sg_wall_read_image(w, &a) == SG_ENOENT, "latency %d: an image after %d frames", latency, k + 1);
		OK(sg_wall_stats_get(w, &ws));
		CHECK(ws.seq == 0, "latency %d: seq %llu names an image not shown yet", latency, (unsigned long long)ws.seq);
	}
	OK(sg_wall_frame(w, root)); /* the last from warm caches */
	if (latency) {
		OK(sg_wall_flush(w));
		OK(sg_wall_flush(w)); /* nothing left: a no-op */
	}
	OK(sg_wall_stats_get(w, &ws));
	CHECK(ws.seq == sg_read_seq(s), "seq %llu, the scene's %llu: the image shows the last frame",
	      (unsigned long long)ws.seq, (unsigned long long)sg_read_seq(s));
	CHECK(ws.local_tiles == (4 + size_ - 1 - rank_) / size_, "local tiles %d", ws.local_tiles);
	{ /* the frames' waits are counted, and polling took at most their time */
		sg_cluster_stats st;
		OK(sg_cluster_stats_get(cl, &st));
		CHECK(st.frame_wait_ns > 0, "no frame wait counted");
		CHECK(st.frame_wait_cpu_ns <= st.frame_wait_ns + 1000000u, "wait CPU %llu ns > wait %llu ns",
		      (unsigned long long)st.frame_wait_cpu_ns, (unsigned long long)st.frame_wait_ns);
	}
	if (rank_ == 0) {
		long nd = -1;
		int md = -1;
		OK(sg_wall_read_image(w, &a));
		wc.cluster = NULL; /* the same wall, as threads of this process */
		OK(sg_wall_create(s, &wc, &local));
		OK(sg_wall_frame(local, root));
		OK(sg_wall_read_image(local, &b));
		OK(sg_image_compare(&a, &b, 0, &nd, &md));
		CHECK(nd == 0, "%ld pixels differ (max %d) between ranks and threads", nd, md);
		{ /* and the picture is not empty */
			long lit = 0;
			size_t i;
			for (i = 0; i < (size_t)a.width * a.height; i++)
				lit += a.rgba[4 * i] || a.rgba[4 * i + 1];
			CHECK(lit > (long)a.width * a.height / 10, "only %ld lit pixels", lit);
		}
		if (getenv("SG_WALL_PNG"))
			OK(sg_image_write_png(&a, getenv("SG_WALL_PNG")));
		OK(sg_wall_destroy(local));
		sg_image_free(&a);
		sg_image_free(&b);
	} else
		CHECK(sg_wall_read_image(w, &a) == SG_ENOENT, "only rank 0 has the wall image");
	if (latency) { /* a commit shows L frames later than with latency 0 */
		float bg[4] = {0.8f, 0.2f, 0.6f, 1};
		long seen[SG_WALL_LATENCY_MAX + 1];
		if (rank_ == 0)
			OK(sg_node_set_background(s, root, bg));
		OK(sg_cluster_sync(cl)); /* every replica has it */
		for (k = 0; k <= latency; k++) {
			OK(sg_wall_frame(w, root));
			OK(sg_wall_flush(w));
			seen[k] = 0;
			if (rank_ == 0) {
				size_t i;
				OK(sg_wall_read_image(w, &a));
				for (i = 0; i < (size_t)a.width * a.height; i++)
					seen[k] += abs(a.rgba[4 * i] - 204) <= 1 && abs(a.rgba[4 * i + 1] - 51) <= 1 &&
					           abs(a.rgba[4 * i + 2] - 153) <= 1;
				sg_image_free(&a);
			}
		}
		for (k = 0; k < latency; k++)
			CHECK(rank_ != 0 || seen[k] == 0, "frame %d, agreed before the commit, shows it (%ld pixels)", k,
			      seen[k]);
		CHECK(rank_ != 0 || seen[latency] > 0, "frame %d after the commit does not show it", latency);
	}
	OK(sg_wall_destroy(w));
	{ /* destroyed, it frees the cluster for a pipelined wall */
		sg_wall *x = NULL;
		wc.cluster = cl; /* rank 0 cleared it for its local wall */
		wc.latency = 1;
		OK(sg_wall_create(s, &wc, &x));
		OK(sg_wall_destroy(x));
	}
	OK(sg_cluster_verify(cl));
	teardown(cl, s);
	return 0;
}

/* ------------------------------------------------------------- writers */
struct wr { sg_scene *s; sg_node root; int rank, n, ops; atomic_int stop; long commits; };

static void *writer(void *arg)
{
	struct wr *w = arg;
	int i;
	sg_node keep[64];
	int nkeep = 0;
	for (i = 0; i < w->ops; i++) {
		sg_node n;
		char name[32];
		float t[3] = {(float)w->rank, (float)i, 0};
		OK(sg_txn_begin(w->s));
		OK(sg_node_create(w->s, &n));
		snprintf(name, sizeof name, "r%d-w%d-%d", w->rank, w->n, i);
		OK(sg_node_set_name(w->s, n, name));
		OK(sg_node_set_translate(w->s, n, t));
		OK(sg_node_add_child(w->s, w->root, n));
		if (i % 3 == 2) { /* some are destroyed again: slots get reused */
			OK(sg_txn_commit(w->s));
			OK(sg_node_destroy(w->s, n));
		} else {
			OK(sg_txn_commit(w->s));
			if (nkeep < 64)
				keep[nkeep++] = n;
		}
		if (i % 10 == 9) { /* an aborted one: burnt generations */
			OK(sg_txn_begin(w->s));
			OK(sg_node_create(w->s, &n));
			OK(sg_txn_abort(w->s));
		}
		w->commits++;
	}
	(void)keep;
	return NULL;
}

static int case_writers(int argc, char **argv)
{
	enum { THREADS = 2, OPS = 60 };
	sg_cluster *cl;
	sg_scene *s;
	sg_node root;
	struct wr w[THREADS];
	pthread_t th[THREADS];
	size_t count = 0;
	int i;
	uint64_t probe = 0;
	setup(&argc, &argv, 0, &cl, &s);
	root = shared_root(cl, s);
	for (i = 0; i < THREADS; i++) {
		memset(&w[i], 0, sizeof w[i]);
		w[i].s = s;
		w[i].root = root;
		w[i].rank = rank_;
		w[i].n = i;
		w[i].ops = OPS;
		pthread_create(&th[i], NULL, writer, &w[i]);
	}
	for (i = 0; i < THREADS; i++)
		pthread_join(th[i], NULL);
	OK(sg_cluster_verify(cl)); /* every replica equal */
	OK(sg_node_get_children(s, root, NULL, 0, &count));
	{
		size_t want = 35 + (size_t)size_ * THREADS * (OPS - OPS / 3);
		CHECK(count == want, "root has %zu children, want %zu", count, want);
	}
	/* A handle made on the last rank names the same object on rank 0. */
	if (rank_ == size_ - 1) {
		sg_node n;
		OK(sg_node_create(s, &n));
		OK(sg_node_set_name(s, n, "made-on-last"));
		probe = n.id;
	}
	MPI_Bcast(&probe, 1, MPI_UINT64_T, size_ - 1, MPI_COMM_WORLD);
	OK(sg_cluster_sync(cl));
	{
		char name[32];
		OK(sg_node_get_name(s, (sg_node){probe}, name, sizeof name));
		CHECK(!strcmp(name, "made-on-last"), "name %s", name);
	}
	{
		sg_cluster_stats st;
		OK(sg_cluster_stats_get(cl, &st));
		CHECK(st.sent >= (uint64_t)THREADS * OPS, "sent %llu", (unsigned long long)st.sent);
		CHECK(size_ == 1 || st.applied > 0, "applied nothing");
	}
	teardown(cl, s);
	return 0;
}

/* ---------------------------------------------------------------- torn */
static void colour(long k, float c[4])
{
	c[0] = (float)(20 + k % 200) / 255;
	c[1] = (float)(20 + (k * 7) % 200) / 255;
	c[2] = (float)(20 + (k * 13) % 200) / 255;
	c[3] = 1;
}

static void *painter(void *arg)
{
	struct wr *w = arg;
	long k = w->rank * 100000;
	while (!atomic_load(&w->stop)) {
		float c[4];
		colour(++k, c);
		OK(sg_node_set_background(w->s, w->root, c));
		w->commits++;
		usleep(500);
	}
	return NULL;
}

/* At least TORN_FRAMES frames; more, up to TORN_FRAMES_MAX, until the
 * writers' changes have shown in TORN_CHANGES of them, so that the tile
 * check meant something.  How many land per frame depends on the machine's
 * load (and on the latency: fewer with agreements made frames ahead), so
 * the count is rank 0's decision, and every rank follows it because a frame
 * is collective. */
enum { TORN_FRAMES = 40, TORN_FRAMES_MAX = 1000, TORN_CHANGES = 6 };

static int case_torn(int argc, char **argv, int latency, int nokeep)
{
	sg_cluster *cl;
	sg_scene *s;
	sg_node root;
	sg_wall_config wc;
	sg_wall *w;
	struct wr p = {0};
	pthread_t th;
	int f, t, more, writers = rank_ < 2, distinct = 0;
	unsigned char last[3] = {0};
	setup_ex(&argc, &argv, 0, nokeep, &cl, &s);
	root = shared_root(cl, s);
	sg_wall_config_default(&wc, 2, 2, 64, 48);
	wc.cluster = cl;
	wc.latency = latency;
	OK(sg_wall_create(s, &wc, &w));
	p.s = s;
	p.root = root;
	p.rank = rank_;
	if (writers)
		pthread_create(&th, NULL, painter, &p);
	for (f = 0, more = 1; more; f++) {
		sg_wall_stats ws;
		uint64_t seq0;
		OK(sg_wall_frame(w, root));
		OK(sg_wall_stats_get(w, &ws));
		seq0 = ws.seq;
		MPI_Bcast(&seq0, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
		CHECK(seq0 == ws.seq, "frame %d: rank 0 drew %llu, this rank %llu", f, (unsigned long long)seq0,
		      (unsigned long long)ws.seq);
		if (rank_ == 0 && f < latency)
			CHECK(sg_wall_read_image(w, &(sg_image){0}) == SG_ENOENT, "latency %d: an image too early", latency);
		else if (rank_ == 0) {
			sg_image im = {0};
			OK(sg_wall_read_image(w, &im));
			for (t = 1; t < 4; t++) {
				const unsigned char *a = im.rgba, *b = im.rgba + 4 * ((size_t)((t / 2) * 95) * im.width + (t % 2) * 127);
				CHECK(!memcmp(a, b, 3), "frame %d: tile %d shows another version (%u,%u,%u vs %u,%u,%u)", f, t,
				      a[0], a[1], a[2], b[0], b[1], b[2]);
			}
			distinct += memcmp(last, im.rgba, 3) != 0;
			memcpy(last, im.rgba, 3);
			sg_image_free(&im);
		}
		more = f + 1 < TORN_FRAMES || (distinct < TORN_CHANGES && f + 1 < TORN_FRAMES_MAX);
		MPI_Bcast(&more, 1, MPI_INT, 0, MPI_COMM_WORLD);
	}
	if (writers) {
		atomic_store(&p.stop, 1);
		pthread_join(th, NULL);
	}
	if (rank_ == 0)
		printf("rank 0: %d distinct images in %d frames\n", distinct, f);
	CHECK(rank_ != 0 || distinct >= TORN_CHANGES, "only %d distinct images in %d frames: writers did not overlap", distinct, f);
	OK(sg_wall_destroy(w));
	OK(sg_cluster_verify(cl));
	teardown(cl, s);
	return 0;
}

/* ------------------------------------------------------------- failures */
static int case_timeout(int argc, char **argv)
{
	sg_cluster *cl;
	sg_scene *s;
	sg_node root;
	sg_wall_config wc;
	sg_wall *w;
	double t0;
	sg_status st;
	setup(&argc, &argv, 1500, &cl, &s);
	root = shared_root(cl, s);
	sg_wall_config_default(&wc, 2, 1, 32, 32);
	wc.cluster = cl;
	OK(sg_wall_create(s, &wc, &w));
	if (rank_ == 1) {
		sleep(30); /* never comes; the job ends first */
		return 0;
	}
	t0 = MPI_Wtime();
	st = sg_wall_frame(w, root);
	CHECK(st == SG_ETIMEDOUT, "frame answered %s", sg_strerror(st));
	CHECK(MPI_Wtime() - t0 < 10, "took %.1f s", MPI_Wtime() - t0);
	printf("rank 0: frame refused as expected: %s\n", sg_errmsg());
	{ /* a long wait spins only spin_us, then sleeps: no core burnt */
		sg_cluster_stats cs;
		OK(sg_cluster_stats_get(cl, &cs));
		CHECK(cs.frame_wait_ns >= 1400000000u, "waited %llu ns", (unsigned long long)cs.frame_wait_ns);
		CHECK(cs.frame_wait_cpu_ns < cs.frame_wait_ns / 2, "waiting took %llu ns of CPU in %llu ns",
		      (unsigned long long)cs.frame_wait_cpu_ns, (unsigned long long)cs.frame_wait_ns);
	}
	CHECK(sg_wall_frame(w, root) == SG_EREMOTE, "a failed cluster stays failed");
	fflush(stdout);
	sg_cluster_destroy(cl); /* ends the job: MPI_Abort(3) */
	return 1;
}

static int case_diverge(int argc, char **argv)
{
	sg_cluster *cl;
	sg_scene *s;
	sg_node root, victim = {0};
	sg_wall_config wc;
	sg_wall *w;
	sg_status st;
	setup(&argc, &argv, 3000, &cl, &s);
	root = shared_root(cl, s);
	sg_wall_config_default(&wc, 2, 1, 32, 32);
	wc.cluster = cl;
	OK(sg_wall_create(s, &wc, &w));
	OK(sg_wall_frame(w, root));
	OK(sg_node_get_children(s, root, &victim, 1, &(size_t){0}));
	if (rank_ == 1) { /* behind the cluster's back: detach, destroy, reattach */
		const struct sgi_repl_ops *ops = s->repl;
		void *arg = s->repl_arg;
		s->repl = NULL;
		OK(sg_node_destroy(s, victim));
		s->repl = ops;
		s->repl_arg = arg;
	}
	MPI_Barrier(MPI_COMM_WORLD);
	if (rank_ == 0)
		OK(sg_node_set_mask(s, victim, 2)); /* does not apply on rank 1 */
	/* Frames do not wait for replication (they draw the newest version
	 * every rank has), so the failure surfaces at the first frame after
	 * rank 1 tried to apply: within its poll interval, bounded here. */
	for (int i = 0; i < 500 && (st = sg_wall_frame(w, root)) == SG_OK; i++)
		usleep(1000);
	CHECK(st == SG_EREMOTE || st == SG_ETIMEDOUT, "frame answered %s", sg_strerror(st));
	printf("rank %d: frame refused as expected: %s\n", rank_, sg_errmsg());
	fflush(stdout);
	sg_cluster_destroy(cl); /* ends the job: MPI_Abort(3) */
	return 1;
}

static int case_die(int argc, char **argv)
{
	sg_cluster *cl;
	sg_scene *s;
	sg_node root;
	setup(&argc, &argv, 5000, &cl, &s);
	root = shared_root(cl, s);
	if (rank_ == 1)
		_exit(5);
	sleep(1);
	(void)sg_node_set_mask(s, root, 3);
	(void)sg_cluster_sync(cl);
	sg_cluster_destroy(cl);
	return 1;
}

int main(int argc, char **argv)
{
	const char *c = argc > 1 ? argv[1] : "";
	setenv("MESA_SHADER_CACHE_DISABLE", "true", 0);
	if (!strcmp(c, "wall"))
		return case_wall(argc, argv, 0);
	if (!strcmp(c, "wall-latency"))
		return case_wall(argc, argv, 1);
	if (!strcmp(c, "wall-latency3"))
		return case_wall(argc, argv, 3);
	if (!strcmp(c, "torn-latency"))
		return case_torn(argc, argv, 1, 0);
	if (!strcmp(c, "torn-latency3"))
		return case_torn(argc, argv, 3, 0);
	if (!strcmp(c, "torn-nokeep"))
		return case_torn(argc, argv, 3, 1);
	if (!strcmp(c, "writers"))
		return case_writers(argc, argv);
	if (!strcmp(c, "torn"))
		return case_torn(argc, argv, 0, 0);
	if (!strcmp(c, "timeout"))
		return case_timeout(argc, argv);
	if (!strcmp(c, "diverge"))
		return case_diverge(argc, argv);
	if (!strcmp(c, "die"))
		return case_die(argc, argv);
	fprintf(stderr, "usage: test_cluster wall|wall-latency[3]|writers|torn|torn-latency[3]|torn-nokeep|timeout|diverge|die\n");
	return 2;
}
