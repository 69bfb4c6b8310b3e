/*
 * test_render_cache.c — the context cache and its keys (paper 4.1, 4.3):
 * a change rebuilds its object exactly once per pipe, nothing else is
 * rebuilt, destroyed objects' GL objects are deleted by each pipe later,
 * textures re-upload on data keys; and the pipe's refusals.
 */
#include <pthread.h>

#include "fault.h"
#include <math.h>

#include "sgt_render.h"

#define W 160
#define H 120


static void stats(sg_pipe *p, sg_pipe_stats *s) { OK(sg_pipe_stats_get(p, s)); }

/* Three coloured boxes side by side, each its own primitive. */
static sg_node boxes(sg_prim prim[3])
{
	static const float col[3][4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}};
	sg_node root, n;
	int i;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 6);
	for (i = 0; i < 3; i++) {
		n = sgt_node_at(scene, root, (float)(i - 1) * 1.6f, 0, 0);
		prim[i] = sgt_box_prim(scene, col[i]);
		OK(sg_node_add_prim(scene, n, prim[i]));
	}
	return root;
}

static void set_colour(sg_prim p, float r, float g, float b)
{
	float col[36 * 4];
	int i;
	for (i = 0; i < 36; i++) {
		col[4 * i] = r;
		col[4 * i + 1] = g;
		col[4 * i + 2] = b;
		col[4 * i + 3] = 1;
	}
	OK(sg_prim_set_array(scene, p, SG_ATTR_COLOR, col, 36, SG_COPY, NULL, NULL));
}

static void test_key_change_rebuilds_once_per_pipe(void **st)
{
	sg_prim prim[3];
	sg_node root = boxes(prim);
	sg_pipe *p[2];
	sg_pipe_config c;
	sg_pipe_stats s0[2], s1[2];
	int i, f;
	(void)st;
	for (i = 0; i < 2; i++) {
		sg_pipe_config_default(&c, W, H);
		c.retained = i ? SG_RETAINED_BUFFERS : SG_RETAINED_DISPLAY_LISTS;
		OK(sg_pipe_create(scene, &c, &p[i]));
		OK(sg_pipe_frame(p[i], root));
		stats(p[i], &s0[i]);
		assert_int_equal(s0[i].rebuilds, 3);
		assert_int_equal(s0[i].gl_alive, 3);
	}
	set_colour(prim[1], 1, 1, 0); /* the middle box turns yellow */
	for (f = 0; f < 3; f++)
		for (i = 0; i < 2; i++)
			OK(sg_pipe_frame(p[i], root));
	for (i = 0; i < 2; i++) {
		sg_image im = {0};
		const unsigned char *px;
		stats(p[i], &s1[i]);
		assert_int_equal(s1[i].rebuilds - s0[i].rebuilds, 1); /* exactly once, per pipe */
		assert_int_equal(s1[i].cache_hits - s0[i].cache_hits, 3 * 3 - 1);
		assert_int_equal(s1[i].gl_alive, 3);
		OK(sg_pipe_read_image(p[i], 0, &im));
		px = sgt_px(&im, W / 2, H / 2);
		assert_true(px[0] > 60 && px[1] > 60 && px[2] < 20);
		sg_image_free(&im);
		OK(sg_pipe_destroy(p[i]));
	}
}

static void test_deferred_deletion(void **st)
{
	sg_prim prim[3];
	sg_node root = boxes(prim), kids[8];
	sg_pipe *p[2];
	sg_pipe_config c;
	sg_pipe_stats s;
	size_t n, i;
	int f;
	(void)st;
	for (i = 0; i < 2; i++) {
		sg_pipe_config_default(&c, W, H);
		c.mode = i ? SG_MODE_MULTISTAGE_PARALLEL : SG_MODE_MULTISTAGE;
		c.delete_budget = 1; /* one per frame: the queue drains over frames */
		OK(sg_pipe_create(scene, &c, &p[i]));
		OK(sg_pipe_frame(p[i], root));
		OK(sg_pipe_flush(p[i]));
		stats(p[i], &s);
		assert_int_equal(s.gl_alive, 3);
	}
	OK(sg_node_get_children(scene, root, kids, 8, &n));
	for (i = 0; i < n; i++)
		OK(sg_node_destroy(scene, kids[i]));
	for (i = 0; i < 3; i++)
		OK(sg_prim_destroy(scene, prim[i]));
	OK(sg_scene_quiesce(scene));
	/* Frames in flight pinned what they drew; render until both pipes have
	 * let go and been told, then drained at one deletion per frame. */
	for (f = 0; f < 8; f++)
		for (i = 0; i < 2; i++) {
			OK(sg_pipe_frame(p[i], root));
			if (f == 2)
				OK(sg_scene_quiesce(scene));
		}
	for (i = 0; i < 2; i++) {
		OK(sg_pipe_flush(p[i]));
		stats(p[i], &s);
		assert_int_equal(s.gl_alive, 0);
		assert_int_equal(s.deletions, 3);
		OK(sg_pipe_destroy(p[i]));
	}
	OK(sg_node_destroy(scene, root));
}

static void test_texture_keys(void **st)
{
	unsigned char red[4] = {255, 0, 0, 255}, green[4] = {0, 255, 0, 255};
	sg_node root, n;
	sg_prim q = sgt_quad_prim(scene, 3);
	sg_texture t;
	sg_props pr;
	sg_pipe *p;
	sg_pipe_config c;
	sg_pipe_stats a, b;
	sg_image im = {0};
	uint64_t id0, d0, id1, d1;
	(void)st;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 4);
	n = sgt_node_at(scene, root, 0, 0, 0);
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_LIGHTING | SG_PROP_DIFFUSE;
	pr.diffuse[0] = pr.diffuse[1] = pr.diffuse[2] = pr.diffuse[3] = 1;
	OK(sg_node_set_props(scene, n, &pr));
	OK(sg_texture_create(scene, 1, 1, red, SG_COPY, NULL, NULL, &t));
	OK(sg_prim_set_texture(scene, q, t));
	OK(sg_node_add_prim(scene, n, q));
	sg_pipe_config_default(&c, W, H);
	OK(sg_pipe_create(scene, &c, &p));
	OK(sg_pipe_frame(p, root));
	OK(sg_pipe_read_image(p, 0, &im));
	assert_true(sgt_px(&im, W / 2, H / 2)[0] > 200 && sgt_px(&im, W / 2, H / 2)[1] < 20);
	sg_image_free(&im);
	stats(p, &a);
	OK(sg_texture_get_keys(scene, t, &id0, &d0));
	OK(sg_texture_set_image(scene, t, 1, 1, green, SG_COPY, NULL, NULL));
	OK(sg_texture_get_keys(scene, t, &id1, &d1));
	assert_true(id1 == id0 && d1 > d0); /* same texture object, new texels */
	OK(sg_pipe_frame(p, root));
	OK(sg_pipe_read_image(p, 0, &im));
	assert_true(sgt_px(&im, W / 2, H / 2)[1] > 200 && sgt_px(&im, W / 2, H / 2)[0] < 20);
	sg_image_free(&im);
	stats(p, &b);
	assert_int_equal(b.rebuilds - a.rebuilds, 1); /* a re-upload, the primitive untouched */
	assert_int_equal(b.gl_alive, a.gl_alive);
	OK(sg_pipe_destroy(p));
}

static void test_malformed_prim_skipped(void **st)
{
	sg_node root, n;
	sg_prim good = sgt_box_prim(scene, NULL), bad;
	float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, nrm[6] = {0, 0, 1, 0, 0, 1};
	uint32_t idx[3] = {0, 1, 7};
	sg_pipe *p;
	sg_pipe_config c;
	sg_pipe_stats s;
	(void)st;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 6);
	n = sgt_node_at(scene, root, 0, 0, 0);
	OK(sg_node_add_prim(scene, n, good));
	OK(sg_prim_create(scene, SG_TRIANGLES, &bad)); /* 3 positions, 2 normals */
	OK(sg_prim_set_array(scene, bad, SG_ATTR_POSITION, pos, 3, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(scene, bad, SG_ATTR_NORMAL, nrm, 2, SG_COPY, NULL, NULL));
	OK(sg_node_add_prim(scene, n, bad));
	OK(sg_prim_create(scene, SG_INDEXED_TRIANGLES, &bad)); /* index out of range */
	OK(sg_prim_set_array(scene, bad, SG_ATTR_POSITION, pos, 3, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(scene, bad, SG_ATTR_INDEX, idx, 3, SG_COPY, NULL, NULL));
	OK(sg_node_add_prim(scene, n, bad));
	sg_pipe_config_default(&c, W, H);
	OK(sg_pipe_create(scene, &c, &p));
	OK(sg_pipe_frame(p, root));
	stats(p, &s);
	assert_int_equal(s.errors, 2);
	assert_int_equal(s.gl_alive, 1); /* the good box was drawn */
	OK(sg_pipe_destroy(p));
}

struct other { sg_pipe *p; sg_node root; sg_status frame, destroy; };
static void *other_thread(void *arg)
{
	struct other *o = arg;
	o->frame = sg_pipe_frame(o->p, o->root);
	o->destroy = sg_pipe_destroy(o->p);
	return NULL;
}

static void test_pipe_refusals(void **st)
{
	sg_pipe_config c;
	sg_pipe *p;
	sg_node root;
	sg_image im = {0};
	struct other o;
	pthread_t th;
	(void)st;
	OK(sg_node_create(scene, &root));
	sg_pipe_config_default(&c, W, H);
	assert_int_equal(sg_pipe_create(NULL, &c, &p), SG_EINVAL);
	assert_int_equal(sg_pipe_create(scene, NULL, &p), SG_EINVAL);
	c.width = 0;
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	sg_pipe_config_default(&c, W, H);
	c.tile_x = 10; /* tile would stick out of its display */
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	sg_pipe_config_default(&c, W, H);
	c.mode = (sg_mode)42;
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	sg_pipe_config_default(&c, W, H);
	c.clear[1] = NAN; /* the one float of the config */
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	assert_non_null(strstr(sg_errmsg(), "clear"));
	c.clear[1] = INFINITY;
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	sg_pipe_config_default(&c, W, H);
	setenv("GALLIUM_DRIVER", "nonsense", 1); /* Mesa would crash on it */
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EGL);
	unsetenv("GALLIUM_DRIVER");

	OK(sg_pipe_create(scene, &c, &p));
	assert_int_equal(sg_pipe_read_image(p, 0, &im), SG_ENOENT);
	assert_int_equal(sg_pipe_wait(p), SG_ESTATE);
	assert_int_equal(sg_pipe_frame(p, (sg_node){12345}), SG_ESTALE);
	OK(sg_pipe_frame_begin(p, root));
	assert_int_equal(sg_pipe_frame_begin(p, root), SG_ESTATE);
	OK(sg_pipe_wait(p));
	assert_int_equal(sg_pipe_read_image(p, 1, &im), SG_EINVAL); /* mono has no right eye */
	assert_int_equal(sg_scene_destroy(scene), SG_EBUSY);
	OK(sg_txn_begin(scene));
	assert_int_equal(sg_pipe_frame(p, root), SG_ESTATE); /* would deadlock the baseline */
	OK(sg_txn_abort(scene));
	/* GL contexts are not to be shared between threads. */
	o.p = p;
	o.root = root;
	assert_int_equal(pthread_create(&th, NULL, other_thread, &o), 0);
	pthread_join(th, NULL);
	assert_int_equal(o.frame, SG_ETHREAD);
	assert_int_equal(o.destroy, SG_ETHREAD);
	OK(sg_pipe_destroy(p));
	OK(sg_pipe_destroy(NULL));
	OK(sg_node_destroy(scene, root));
}

static void test_pipe_create_oom(void **st)
{
	sg_pipe_config c;
	sg_pipe *p = NULL;
	long n;
	int done = 0;
	(void)st;
	sg_pipe_config_default(&c, W, H);
	c.mode = SG_MODE_MULTISTAGE_PARALLEL;
	for (n = 0; n < 64 && !done; n++) {
		sg_status s;
		sgi_fault_fail_after(n);
		s = sg_pipe_create(scene, &c, &p);
		if (sgi_fault_hits() == 0) {
			sgi_fault_fail_after(-1);
			OK(s);
			done = 1;
		} else {
			sgi_fault_fail_after(-1);
			if (s == SG_OK)
				OK(sg_pipe_destroy(p)); /* a tolerated failure (e.g. listener queue) */
			else
				assert_int_equal(s, SG_ENOMEM);
			continue;
		}
		OK(sg_pipe_destroy(p));
	}
	assert_true(done);
}

/* The N-th allocation fails during a frame, for every N a frame reaches:
 * the frame answers SG_OK or SG_ENOMEM (drawing what it could), never
 * crashes, and the next frames draw the whole scene again.  Covers the
 * view stage's lists, the cache tables, rebuilds and the deletion queue. */
static void test_frame_alloc_failures(void **st)
{
	sg_prim prim[3];
	sg_node root = boxes(prim);
	unsigned char texels[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
	sg_texture t;
	sg_pipe_config c;
	long n;
	int done = 0, mode;
	(void)st;
	OK(sg_texture_create(scene, 2, 2, texels, SG_COPY, NULL, NULL, &t));
	OK(sg_prim_set_texture(scene, prim[0], t));
	for (mode = 0; mode < SG_MODE_COUNT; mode++) {
		sg_pipe *p;
		sg_image ref = {0}, im = {0};
		long nd;
		int md;
		sg_pipe_config_default(&c, W, H);
		c.mode = (sg_mode)mode;
		OK(sg_pipe_create(scene, &c, &p));
		OK(sg_pipe_frame(p, root));
		OK(sg_pipe_flush(p));
		OK(sg_pipe_read_image(p, 0, &ref));
		for (n = 0, done = 0; n < 400 && !done; n++) {
			sg_status s;
			set_colour(prim[1], (float)(n % 7) / 7.0f, 1, 0); /* a rebuild in every frame */
			sgi_fault_fail_after(n);
			s = sg_pipe_frame(p, root);
			done = sgi_fault_hits() == 0;
			sgi_fault_fail_after(-1);
			if (s != SG_OK)
				assert_int_equal(s, SG_ENOMEM);
		}
		assert_true(done);
		/* Whatever failed, the pipe recovers: the same scene, the same image. */
		set_colour(prim[1], 0, 1, 0);
		OK(sg_pipe_frame(p, root));
		OK(sg_pipe_frame(p, root));
		OK(sg_pipe_flush(p));
		OK(sg_pipe_read_image(p, 0, &im));
		OK(sg_image_compare(&ref, &im, 0, &nd, &md));
		assert_int_equal(nd, 0);
		sg_image_free(&ref);
		sg_image_free(&im);
		OK(sg_pipe_destroy(p));
	}
	OK(sg_prim_set_texture(scene, prim[0], SG_NULL_TEXTURE));
	OK(sg_texture_destroy(scene, t));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_frame_alloc_failures),
		cmocka_unit_test(test_key_change_rebuilds_once_per_pipe),
		cmocka_unit_test(test_deferred_deletion),
		cmocka_unit_test(test_texture_keys),
		cmocka_unit_test(test_malformed_prim_skipped),
		cmocka_unit_test(test_pipe_refusals),
		cmocka_unit_test(test_pipe_create_oom),
	};
	return cmocka_run_group_tests(tests, sgt_group_setup, sgt_group_teardown);
}
