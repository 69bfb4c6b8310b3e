/*
 * test_frame_accuracy.c — every frame draws one version of the scene.
 *
 * A writer commits transactions that change the colour of K objects
 * together, move them together, and swap whole subtrees; every frame of a
 * pipe in every processing mode is checked from its pixels: all old or all
 * new, never a mix.  What each backend guarantees (docs/design.md): both
 * draw each frame from one snapshot held by a pin (mutex: frames exclude
 * writers; rcu: frames overlap writers), so both must show zero torn
 * frames.  A control run with a writer that skips the transaction must
 * show torn frames, so the check is known to see them.
 *
 * Also here: churn (100k objects created and destroyed while two pipes
 * render; no GL object left) and overlap (rcu: a writer's commit returns
 * while a frame is in progress; mutex: it waits for the frame).
 */
#include <pthread.h>
#include <stdatomic.h>
#include <time.h>
#include <unistd.h>

#include "sgt_render.h"

#define W 160
#define H 120
#define K 6

static sg_node root, row[K], groups[2];
static atomic_int stop, broken;
static atomic_long commits;


static double scale(void)
{
	const char *s = getenv("SG_STRESS_SCALE");
	return s ? atof(s) : 1.0;
}

static void unlit(sg_node n, float r, float g, float b)
{
	sg_props pr;
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_LIGHTING | SG_PROP_DIFFUSE;
	pr.diffuse[0] = r;
	pr.diffuse[1] = g;
	pr.diffuse[2] = b;
	pr.diffuse[3] = 1;
	OK(sg_node_set_props(scene, n, &pr));
}

/* Row 1 (top): K quads that change colour and move together.  Row 2: one
 * of two groups of K quads, red or green, swapped whole. */
static void build(void)
{
	sg_prim q;
	sg_camera3d c;
	int i, g;
	OK(sg_scene_create(NULL, &scene));
	q = sgt_quad_prim(scene, 0.3f);
	OK(sg_node_create(scene, &root));
	memset(&c, 0, sizeof c);
	c.eye[2] = 10;
	c.up[1] = 1;
	c.projection = SG_ORTHOGRAPHIC;
	c.ortho_height = 6;
	c.znear = 1;
	c.zfar = 100;
	OK(sg_node_set_camera3d(scene, root, &c));
	for (i = 0; i < K; i++) {
		row[i] = sgt_node_at(scene, root, (float)i - (K - 1) / 2.0f, 1.5f, 0);
		unlit(row[i], 1, 1, 1);
		OK(sg_node_add_prim(scene, row[i], q));
	}
	for (g = 0; g < 2; g++) {
		OK(sg_node_create(scene, &groups[g]));
		for (i = 0; i < K; i++) {
			sg_node n = sgt_node_at(scene, groups[g], (float)i - (K - 1) / 2.0f, -1.5f, 0);
			unlit(n, g == 0, g == 1, 0);
			OK(sg_node_add_prim(scene, n, q));
		}
	}
	OK(sg_node_add_child(scene, root, groups[0]));
}

static void txn_begin(void)
{
	if (!atomic_load(&broken))
		OK(sg_txn_begin(scene));
}
static void txn_commit(void)
{
	if (!atomic_load(&broken))
		OK(sg_txn_commit(scene));
	atomic_fetch_add(&commits, 1);
}

static void *writer(void *a)
{
	long v = 0;
	(void)a;
	while (!atomic_load(&stop)) {
		int i, kind = (int)(v % 3);
		struct timespec pause = {0, 100000};
		v++;
		txn_begin();
		if (kind == 0) {
			float c = (float)(v % 5) * 0.2f + 0.1f;
			for (i = 0; i < K; i++)
				unlit(row[i], c, 1 - c, 0.5f);
		} else if (kind == 1) {
			float y = (v / 3) % 2 ? 1.9f : 1.5f;
			for (i = 0; i < K; i++) {
				float t[3] = {(float)i - (K - 1) / 2.0f, y, 0};
				OK(sg_node_set_translate(scene, row[i], t));
			}
		} else {
			size_t n;
			sg_node kids[K + 2], kid;
			/* The attached group is root's last child. */
			OK(sg_node_get_children(scene, root, kids, K + 2, &n));
			kid = kids[n - 1];
			OK(sg_node_remove_child(scene, root, kid));
			OK(sg_node_add_child(scene, root, kid.id == groups[0].id ? groups[1] : groups[0]));
		}
		txn_commit();
		nanosleep(&pause, NULL);
	}
	return NULL;
}

/* Pixel centres of quad i in row 1 (at y = 1.5 or 1.9) and row 2. */
static const unsigned char *at(const sg_image *im, float x, float y)
{
	int px = (int)((x / (6.0f * W / H) + 0.5f) * W), py = (int)((0.5f - y / 6.0f) * H);
	return sgt_px(im, px, py);
}

static int covered(const unsigned char *p) { return p[0] > 10 || p[1] > 10 || p[2] > 10; }

/* 0 if the image shows one version, else 1. */
static int torn(const sg_image *im)
{
	const unsigned char *first = NULL;
	int i, up0 = -1, red0 = -1;
	for (i = 0; i < K; i++) {
		float x = (float)i - (K - 1) / 2.0f;
		/* 1.7 lies inside the quad at 1.5 and at 1.9; 1.3 only at 1.5. */
		const unsigned char *mid = at(im, x, 1.7f), *low = at(im, x, 1.25f), *r2 = at(im, x, -1.5f);
		int up = !covered(low), red;
		if (!covered(mid) || !covered(r2))
			return 1;
		if (!first)
			first = mid;
		else if (abs(mid[0] - first[0]) > 3 || abs(mid[1] - first[1]) > 3 || abs(mid[2] - first[2]) > 3)
			return 1; /* colours mixed */
		if (up0 < 0)
			up0 = up;
		else if (up != up0)
			return 1; /* positions mixed */
		red = r2[0] > 128 && r2[1] < 30;
		if (!red && !(r2[1] > 128 && r2[0] < 30))
			return 1;
		if (red0 < 0)
			red0 = red;
		else if (red != red0)
			return 1; /* subtrees mixed */
	}
	return 0;
}

static long run_modes(double seconds, long *frames_out, long per_mode[SG_MODE_COUNT])
{
	long total_torn = 0, frames = 0;
	int m;
	for (m = 0; m < SG_MODE_COUNT; m++) {
		sg_pipe_config c;
		sg_pipe *p;
		double end = sgt_now() + seconds;
		long f = 0;
		sg_pipe_config_default(&c, W, H);
		c.mode = (sg_mode)m;
		OK(sg_pipe_create(scene, &c, &p));
		per_mode[m] = 0;
		while (sgt_now() < end || f < 20) {
			sg_image im = {0};
			OK(sg_pipe_frame(p, root));
			if (sg_pipe_read_image(p, 0, &im) != SG_OK)
				continue; /* latency modes: no image after the first call */
			per_mode[m] += torn(&im);
			sg_image_free(&im);
			f++;
		}
		OK(sg_pipe_destroy(p));
		total_torn += per_mode[m];
		frames += f;
	}
	*frames_out = frames;
	return total_torn;
}

static void test_no_torn_frames(void **st)
{
	pthread_t th;
	long frames, per_mode[SG_MODE_COUNT], t, c0;
	(void)st;
	build();
	atomic_store(&stop, 0);
	atomic_store(&broken, 0);
	c0 = atomic_load(&commits);
	assert_int_equal(pthread_create(&th, NULL, writer, NULL), 0);
	t = run_modes(0.5 * scale(), &frames, per_mode);
	atomic_store(&stop, 1);
	pthread_join(th, NULL);
	printf("%s: %ld frames, %ld commits, torn per mode: %ld %ld %ld %ld\n", sg_backend_name(), frames,
	       atomic_load(&commits) - c0, per_mode[0], per_mode[1], per_mode[2], per_mode[3]);
	assert_true(atomic_load(&commits) - c0 > 20); /* the writer really ran during the frames */
	assert_int_equal(t, 0);
	OK(sg_scene_destroy(scene));
}

static void test_broken_writer_is_caught(void **st)
{
	pthread_t th;
	long frames, per_mode[SG_MODE_COUNT], t = 0;
	double end;
	(void)st;
	build();
	atomic_store(&stop, 0);
	atomic_store(&broken, 1);
	assert_int_equal(pthread_create(&th, NULL, writer, NULL), 0);
	/* A writer without transactions commits each object alone: frames land
	 * between its commits.  Keep drawing until one is caught (bounded). */
	for (end = sgt_now() + 20 * scale(); t == 0 && sgt_now() < end;)
		t += run_modes(0.2, &frames, per_mode);
	atomic_store(&stop, 1);
	pthread_join(th, NULL);
	printf("%s: broken writer caught in %ld frames\n", sg_backend_name(), t);
	assert_true(t > 0);
	OK(sg_scene_destroy(scene));
}

/* ------------------------------------------------------------- churn */
struct churn_pipe { sg_scene *s; sg_node root; sg_mode mode; atomic_long frames; sg_pipe_stats st; };

static void *churn_pipe(void *a)
{
	struct churn_pipe *cp = a;
	sg_pipe_config c;
	sg_pipe *p;
	sg_pipe_config_default(&c, 64, 48);
	c.mode = cp->mode;
	if (sg_pipe_create(cp->s, &c, &p) != SG_OK)
		return NULL;
	while (!atomic_load(&stop)) {
		if (sg_pipe_frame(p, cp->root) != SG_OK)
			break;
		atomic_fetch_add(&cp->frames, 1);
	}
	/* Everything is destroyed now: frames drain the deletion queue, at most
	 * delete_budget (256) a frame, once the reclaimer has let the slots go. */
	{
		int f;
		for (f = 0; f < 2000; f++) {
			sg_pipe_stats ps;
			sg_pipe_frame(p, cp->root);
			sg_pipe_stats_get(p, &ps);
			if (ps.gl_alive == 0 && f > 2)
				break;
			if (f % 8 == 2)
				sg_scene_quiesce(cp->s);
		}
	}
	sg_pipe_flush(p);
	sg_pipe_stats_get(p, &cp->st);
	sg_pipe_destroy(p);
	return NULL;
}

static void test_churn(void **st)
{
	long total = (long)(100000 * (scale() < 1 ? scale() : 1)), made = 0;
	const char *tsan = getenv("SG_CHURN_OBJECTS");
	sg_scene *s;
	sg_node r, grp;
	struct churn_pipe cp[2];
	pthread_t th[2];
	sg_scene_stats ss;
	int i;
	(void)st;
	if (tsan)
		total = atol(tsan);
	OK(sg_scene_create(NULL, &s));
	scene = s;
	OK(sg_node_create(s, &r));
	sgt_camera(s, r, 0, 0, 40);
	OK(sg_node_create(s, &grp));
	OK(sg_node_add_child(s, r, grp));
	atomic_store(&stop, 0);
	for (i = 0; i < 2; i++) {
		cp[i].s = s;
		cp[i].root = r;
		cp[i].mode = i ? SG_MODE_MULTISTAGE_PARALLEL : SG_MODE_MULTISTAGE;
		atomic_init(&cp[i].frames, 0);
		assert_int_equal(pthread_create(&th[i], NULL, churn_pipe, &cp[i]), 0);
	}
	/* Batches of 100 leaves, each its own node and primitive, created and,
	 * one batch later, destroyed: 100k objects through the pools. */
	{
		sg_node prev[100], cur[100];
		sg_prim pprev[100], pcur[100];
		int have_prev = 0;
		while (made < total) {
			OK(sg_txn_begin(s));
			for (i = 0; i < 100; i++) {
				cur[i] = sgt_node_at(s, grp, (float)(i % 10) - 5, (float)(i / 10) - 5, 0);
				pcur[i] = sgt_box_prim(s, NULL);
				OK(sg_node_add_prim(s, cur[i], pcur[i]));
			}
			OK(sg_txn_commit(s));
			if (have_prev) {
				OK(sg_txn_begin(s));
				for (i = 0; i < 100; i++) {
					OK(sg_node_destroy(s, prev[i]));
					OK(sg_prim_destroy(s, pprev[i]));
				}
				OK(sg_txn_commit(s));
			}
			memcpy(prev, cur, sizeof prev);
			memcpy(pprev, pcur, sizeof pprev);
			have_prev = 1;
			made += 200;
		}
		/* Every pipe draws the last batch (two frames: one of latency)
		 * before it goes, so that each has GL objects to delete: under a
		 * sanitizer on a loaded machine the churn can outrun a pipe's
		 * start.  Bounded: 20 s. */
		for (i = 0; i < 2; i++) {
			long f0 = atomic_load(&cp[i].frames);
			int waited;
			for (waited = 0; waited < 20000 && atomic_load(&cp[i].frames) < f0 + 2; waited++)
				usleep(1000);
			assert_true(atomic_load(&cp[i].frames) >= f0 + 2);
		}
		for (i = 0; i < 100; i++) {
			OK(sg_node_destroy(s, prev[i]));
			OK(sg_prim_destroy(s, pprev[i]));
		}
	}
	atomic_store(&stop, 1);
	for (i = 0; i < 2; i++) {
		pthread_join(th[i], NULL);
		assert_true(atomic_load(&cp[i].frames) > 0);
		assert_int_equal(cp[i].st.gl_alive, 0); /* every GL object deleted by its own pipe */
		assert_true(cp[i].st.deletions > 0);
	}
	OK(sg_node_destroy(s, grp));
	OK(sg_node_destroy(s, r));
	OK(sg_scene_quiesce(s));
	OK(sg_scene_stats_get(s, &ss));
	printf("after quiesce: nodes %lu prims %lu versions %lu pending %lu\n", (unsigned long)ss.nodes,
	       (unsigned long)ss.prims, (unsigned long)ss.versions_live, (unsigned long)ss.retired_pending);
	assert_int_equal(ss.nodes + ss.prims, 0);
	assert_int_equal(ss.versions_live, 0);
	printf("churn: %ld objects, frames %ld / %ld\n", made, atomic_load(&cp[0].frames), atomic_load(&cp[1].frames));
	OK(sg_scene_destroy(s));
}

/* ----------------------------------------------------------- overlap */
static atomic_int in_frame_cb, release_frame;
static double released_at;

/* A render callback that holds the frame open until told to go on. */
static void hold(sg_node n, void *u)
{
	double end = sgt_now() + 10;
	(void)n;
	(void)u;
	atomic_store(&in_frame_cb, 1);
	while (!atomic_load(&release_frame) && sgt_now() < end) {
		struct timespec ts = {0, 1000000};
		nanosleep(&ts, NULL);
	}
}

static void wait_in_frame(void)
{
	while (!atomic_load(&in_frame_cb)) {
		struct timespec ts = {0, 1000000};
		nanosleep(&ts, NULL);
	}
}

struct ov { sg_node n; double returned_at; sg_status st; };
static void *ov_writer(void *a)
{
	struct ov *o = a;
	float t[3] = {1, 2, 3};
	wait_in_frame();
	o->st = sg_node_set_translate(scene, o->n, t);
	o->returned_at = sgt_now();
	return NULL;
}

static void *ov_releaser(void *a)
{
	struct timespec ts = {0, 300000000};
	(void)a;
	wait_in_frame();
	nanosleep(&ts, NULL);
	released_at = sgt_now();
	atomic_store(&release_frame, 1);
	return NULL;
}

/* rcu: a writer's commit returns while a frame is being drawn.  mutex: the
 * frame excludes writers, so it returns only after the frame. */
static void test_overlap(void **st)
{
	sg_pipe_config c;
	sg_pipe *p;
	pthread_t tw, tr;
	struct ov o = {{0}, 0, SG_OK};
	int rcu = sgt_writers_overlap_readers();
	(void)st;
	OK(sg_scene_create(NULL, &scene));
	OK(sg_node_create(scene, &root));
	o.n = sgt_node_at(scene, root, 0, 0, 0);
	OK(sg_node_add_prim(scene, o.n, sgt_box_prim(scene, NULL)));
	OK(sg_node_set_render_callbacks(scene, o.n, hold, NULL, NULL));
	atomic_store(&in_frame_cb, 0);
	atomic_store(&release_frame, 0);
	sg_pipe_config_default(&c, 32, 32);
	OK(sg_pipe_create(scene, &c, &p));
	assert_int_equal(pthread_create(&tw, NULL, ov_writer, &o), 0);
	assert_int_equal(pthread_create(&tr, NULL, ov_releaser, NULL), 0);
	OK(sg_pipe_frame(p, root)); /* multistage: held open in hold() for 300 ms */
	pthread_join(tw, NULL);
	pthread_join(tr, NULL);
	OK(o.st);
	printf("%s: writer returned %+.1f ms relative to the frame's release\n", sg_backend_name(),
	       (o.returned_at - released_at) * 1e3);
	if (rcu)
		assert_true(o.returned_at < released_at);
	else
		assert_true(o.returned_at >= released_at);
	OK(sg_pipe_destroy(p));
	OK(sg_scene_destroy(scene));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_no_torn_frames),
		cmocka_unit_test(test_broken_writer_is_caught),
		cmocka_unit_test(test_churn),
		cmocka_unit_test(test_overlap),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
