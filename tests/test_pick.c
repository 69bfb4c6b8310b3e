/*
 * test_pick.c — picking (sg_pipe_pick, sg_pipe_pick_all): known objects of
 * a known scene, on a stereo pipe, through transforms, on a tile of a wall, the subtrees a
 * frame would not draw, refusals, and picking while writers edit.
 */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>

#include "sgt_render.h"

#define W 320
#define H 240

static sg_node root, boxn[3];
static sg_prim box;

static int setup(void **st)
{
	int i;
	if (sgt_group_setup(st))
		return -1;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 6);
	box = sgt_box_prim(scene, NULL);
	for (i = 0; i < 3; i++) {
		boxn[i] = sgt_node_at(scene, root, (float)(i - 1) * 1.6f, 0, 0);
		OK(sg_node_add_prim(scene, boxn[i], box));
	}
	return 0;
}

/* Where a point of the camera frame lands in a W x H image (camera at z=6,
 * fovy 45, looking down -z). */
static void project(float x, float y, float z, int *px, int *py)
{
	float t = tanf(22.5f * (float)M_PI / 180.0f), d = 6 - z;
	*px = (int)((x / (d * t * (float)W / H) + 1) * 0.5f * W);
	*py = (int)((1 - y / (d * t)) * 0.5f * H);
}

static sg_pipe *pipe_new(void)
{
	sg_pipe_config c;
	sg_pipe *p;
	sg_pipe_config_default(&c, W, H);
	OK(sg_pipe_create(scene, &c, &p));
	return p;
}

static void test_known_objects(void **st)
{
	sg_pipe *p = pipe_new();
	int i;
	(void)st;
	for (i = 0; i < 3; i++) {
		sg_pick_hit h;
		int x, y;
		project((float)(i - 1) * 1.6f, 0, 0.5f, &x, &y);
		OK(sg_pipe_pick(p, root, x, y, &h));
		assert_int_equal(h.node.id, boxn[i].id);
		assert_int_equal(h.prim.id, box.id);
		assert_true(fabsf(h.point[2] - 0.5f) < 1e-3f); /* the front face */
		assert_true(fabsf(h.point[0] - (float)(i - 1) * 1.6f) < 0.05f);
		assert_true(h.depth > 0 && h.depth < 1);
		assert_true(h.triangle < 12);
	}
	{
		sg_pick_hit h;
		assert_int_equal(sg_pipe_pick(p, root, 2, 2, &h), SG_ENOENT); /* background */
	}
	OK(sg_pipe_destroy(p));
}

static void test_all_hits_sorted(void **st)
{
	sg_pipe *p = pipe_new();
	sg_node behind = sgt_node_at(scene, root, 0, 0, -3);
	sg_pick_hit h[16];
	size_t n, i;
	(void)st;
	OK(sg_node_add_prim(scene, behind, box));
	OK(sg_pipe_pick_all(p, root, W / 2, H / 2, h, 16, &n));
	/* Front and back face of the middle box, then of the one behind it. */
	assert_int_equal(n, 4);
	for (i = 1; i < n; i++)
		assert_true(h[i].distance >= h[i - 1].distance && h[i].depth >= h[i - 1].depth);
	assert_int_equal(h[0].node.id, boxn[1].id);
	assert_int_equal(h[3].node.id, behind.id);
	assert_true(fabsf(h[0].point[2] - 0.5f) < 1e-3f && fabsf(h[1].point[2] + 0.5f) < 1e-3f);
	assert_true(fabsf(h[2].point[2] + 2.5f) < 1e-3f && fabsf(h[3].point[2] + 3.5f) < 1e-3f);
	/* Fewer slots than hits: the nearest ones, and the full count. */
	OK(sg_pipe_pick_all(p, root, W / 2, H / 2, h, 1, &n));
	assert_int_equal(n, 4);
	assert_int_equal(h[0].node.id, boxn[1].id);
	OK(sg_node_destroy(scene, behind));
	OK(sg_pipe_destroy(p));
}

/* A stereo pipe picks through one mono channel: each hit once, where a mono
 * pipe finds it (the view stage's picker sink asks for one channel). */
static void test_stereo_pipe_picks_once(void **st)
{
	sg_pipe_config c;
	sg_pipe *mono = pipe_new(), *pair;
	sg_pick_hit a[16], b[16];
	size_t na, nb;
	int x, y;
	(void)st;
	sg_pipe_config_default(&c, W, H);
	c.stereo = SG_STEREO_PAIR;
	OK(sg_pipe_create(scene, &c, &pair));
	project(0, 0, 0.5f, &x, &y);
	OK(sg_pipe_pick_all(mono, root, x, y, a, 16, &na));
	OK(sg_pipe_pick_all(pair, root, x, y, b, 16, &nb));
	assert_true(na >= 2); /* the box's front and back */
	assert_int_equal(nb, na);
	assert_int_equal(b[0].node.id, a[0].node.id);
	assert_true(fabsf(b[0].distance - a[0].distance) < 1e-5f);
	OK(sg_pipe_destroy(pair));
	OK(sg_pipe_destroy(mono));
}

static void test_through_transforms(void **st)
{
	sg_pipe *p = pipe_new();
	sg_node parent = sgt_node_at(scene, root, 0, 1.5f, 0), child;
	float sc[3] = {0.5f, 0.5f, 0.5f}, axis[3] = {0, 0, 1};
	sg_pick_hit h;
	int x, y;
	(void)st;
	OK(sg_node_set_scale(scene, parent, sc));
	OK(sg_node_set_rotate(scene, parent, (float)M_PI / 4, axis));
	child = sgt_node_at(scene, parent, 0, 0, 2); /* z = 2 in the parent: 1 after its scale */
	OK(sg_node_add_prim(scene, child, box));
	/* Its front face lies at z = 1 + 0.25; centre (0, 1.5). */
	project(0, 1.5f, 1.25f, &x, &y);
	OK(sg_pipe_pick(p, root, x, y, &h));
	assert_int_equal(h.node.id, child.id);
	assert_true(fabsf(h.point[2] - 1.25f) < 1e-3f);
	assert_true(fabsf(h.point[1] - 1.5f) < 0.05f);
	/* Switched off: not hit; masked into the 2D pass: not hit. */
	OK(sg_node_set_switch(scene, parent, -1));
	assert_int_equal(sg_pipe_pick(p, root, x, y, &h), SG_ENOENT);
	OK(sg_node_set_group(scene, parent));
	OK(sg_node_set_mask(scene, child, SG_PASS_2D | SG_CHANNEL_BOTH));
	assert_int_equal(sg_pipe_pick(p, root, x, y, &h), SG_ENOENT);
	OK(sg_node_set_mask(scene, child, SG_MASK_DEFAULT));
	OK(sg_pipe_pick(p, root, x, y, &h));
	OK(sg_node_destroy(scene, child));
	OK(sg_node_destroy(scene, parent));
	OK(sg_pipe_destroy(p));
}

static void test_tile_of_a_wall(void **st)
{
	sg_pipe *whole = pipe_new(), *tile;
	sg_pipe_config c;
	int x, y;
	(void)st;
	sg_pipe_config_default(&c, W / 2, H / 2);
	c.display_width = W;
	c.display_height = H;
	c.tile_x = W / 2; /* the top-right tile */
	c.tile_y = 0;
	OK(sg_pipe_create(scene, &c, &tile));
	for (y = 0; y < H / 2; y += 7)
		for (x = W / 2; x < W; x += 9) {
			sg_pick_hit a, b;
			sg_status sa = sg_pipe_pick(whole, root, x, y, &a), sb = sg_pipe_pick(tile, root, x - W / 2, y, &b);
			assert_int_equal(sa, sb);
			if (sa == SG_OK) {
				assert_int_equal(a.node.id, b.node.id);
				assert_true(fabsf(a.distance - b.distance) < 1e-3f);
			}
		}
	/* And the right box is in that tile. */
	project(1.6f, 0.4f, 0.5f, &x, &y);
	{
		sg_pick_hit h;
		OK(sg_pipe_pick(tile, root, x - W / 2, y, &h));
		assert_int_equal(h.node.id, boxn[2].id);
	}
	OK(sg_pipe_destroy(tile));
	OK(sg_pipe_destroy(whole));
}

struct other { sg_pipe *p; sg_status st; };
static void *other_thread(void *a)
{
	struct other *o = a;
	sg_pick_hit h;
	o->st = sg_pipe_pick(o->p, root, 1, 1, &h);
	return NULL;
}

static void test_refusals(void **st)
{
	sg_pipe *p = pipe_new();
	sg_pick_hit h;
	size_t n;
	struct other o;
	pthread_t th;
	(void)st;
	assert_int_equal(sg_pipe_pick(p, root, -1, 0, &h), SG_EINVAL);
	assert_int_equal(sg_pipe_pick(p, root, W, 0, &h), SG_EINVAL);
	assert_int_equal(sg_pipe_pick(p, root, 0, 0, NULL), SG_EINVAL);
	assert_int_equal(sg_pipe_pick(NULL, root, 0, 0, &h), SG_EINVAL);
	assert_int_equal(sg_pipe_pick_all(p, root, 0, 0, NULL, 4, &n), SG_EINVAL);
	assert_int_equal(sg_pipe_pick(p, (sg_node){999}, 10, 10, &h), SG_ESTALE);
	o.p = p;
	assert_int_equal(pthread_create(&th, NULL, other_thread, &o), 0);
	pthread_join(th, NULL);
	assert_int_equal(o.st, SG_ETHREAD);
	OK(sg_pipe_frame_begin(p, root));
	assert_int_equal(sg_pipe_pick(p, root, 1, 1, &h), SG_ESTATE);
	OK(sg_pipe_wait(p));
	OK(sg_pipe_destroy(p));
}

/* A writer moves the middle box up and back, in transactions; every pick
 * at its lower position sees it there or not at all — never anything else. */
static atomic_int stop;
static void *mover(void *a)
{
	int k = 0;
	(void)a;
	while (!atomic_load(&stop)) {
		float t[3] = {0, (k++ & 1) ? 3.0f : 0.0f, 0};
		struct timespec ts = {0, 200000};
		sg_node_set_translate(scene, boxn[1], t);
		nanosleep(&ts, NULL);
	}
	return NULL;
}

static void test_while_writers_edit(void **st)
{
	sg_pipe *p = pipe_new();
	pthread_t th;
	int i, hits = 0, misses = 0;
	float t0[3] = {0, 0, 0};
	(void)st;
	atomic_store(&stop, 0);
	assert_int_equal(pthread_create(&th, NULL, mover, NULL), 0);
	for (i = 0; i < 400; i++) {
		sg_pick_hit h;
		struct timespec ts = {0, 50000};
		sg_status s;
		nanosleep(&ts, NULL); /* spread the picks over the writer's moves */
		s = sg_pipe_pick(p, root, W / 2, H / 2, &h);
		if (s == SG_OK) {
			assert_int_equal(h.node.id, boxn[1].id);
			assert_true(fabsf(h.point[2] - 0.5f) < 1e-3f && fabsf(h.point[1]) < 0.5f);
			hits++;
		} else {
			assert_int_equal(s, SG_ENOENT);
			misses++;
		}
	}
	atomic_store(&stop, 1);
	pthread_join(th, NULL);
	OK(sg_node_set_translate(scene, boxn[1], t0));
	printf("picks while moving: %d hits, %d misses\n", hits, misses);
	assert_true(hits > 0);
	OK(sg_pipe_destroy(p));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_known_objects),
		cmocka_unit_test(test_all_hits_sorted),
		cmocka_unit_test(test_stereo_pipe_picks_once),
		cmocka_unit_test(test_through_transforms),
		cmocka_unit_test(test_tile_of_a_wall),
		cmocka_unit_test(test_refusals),
		cmocka_unit_test(test_while_writers_edit),
	};
	return cmocka_run_group_tests(tests, setup, sgt_group_teardown);
}
