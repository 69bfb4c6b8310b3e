/*
 * test_wall.c — tiled walls in one process (sg/wall.h): the wall's image is
 * the image its tiles' pipes draw one by one, every tile of a frame shows
 * the same snapshot while a writer commits, and bad use is refused.
 */
#include "sgt_render.h"

#include <pthread.h>
#include <stdatomic.h>
#include <time.h>

static sg_node build(sg_scene *s)
{
	sg_node root = sgt_node_at(s, (sg_node){0}, 0, 0, 0), n;
	int x, y;
	sgt_camera(s, root, 0, 0, 12);
	for (y = -2; y <= 2; y++)
		for (x = -3; x <= 3; x++) {
			float c[4] = {(x + 3) / 6.0f, (y + 2) / 4.0f, 0.5f, 1};
			n = sgt_node_at(s, root, x * 1.6f, y * 1.6f, 0);
			OK(sg_node_add_prim(s, n, sgt_box_prim(s, c)));
		}
	return root;
}

static void test_wall_is_its_tiles(void **state)
{
	enum { TW = 96, TH = 64 };
	sg_scene *s;
	sg_node root;
	sg_wall_config wc;
	sg_wall *w;
	sg_wall_stats st;
	sg_image wall = {0}, ref = {0}, tile;
	int t, mode;
	(void)state;
	OK(sg_scene_create(NULL, &s));
	root = build(s);
	OK(sg_image_alloc(&ref, 2 * TW, 2 * TH));
	for (t = 0; t < 4; t++) {
		sg_pipe_config c;
		sg_pipe_config_default(&c, TW, TH);
		c.display_width = 2 * TW;
		c.display_height = 2 * TH;
		c.tile_x = (t % 2) * TW;
		c.tile_y = (t / 2) * TH;
		tile = sgt_render(s, root, &c);
		OK(sg_image_blit(&ref, c.tile_x, c.tile_y, &tile));
		sg_image_free(&tile);
	}
	for (mode = SG_MODE_SERIAL; mode <= SG_MODE_MULTISTAGE; mode++) {
		sg_wall_config_default(&wc, 2, 2, TW, TH);
		wc.pipe.mode = (sg_mode)mode;
		OK(sg_wall_create(s, &wc, &w));
		assert_int_equal(sg_wall_read_image(w, &wall), SG_ENOENT);
		OK(sg_wall_frame(w, root));
		OK(sg_wall_read_image(w, &wall));
		assert_int_equal(wall.width, 2 * TW);
		{
			long nd = -1;
			int md = -1;
			const unsigned char *kept = wall.rgba;
			OK(sg_image_compare(&wall, &ref, 0, &nd, &md));
			assert_int_equal(nd, 0); /* pixel-identical */
			OK(sg_wall_read_image(w, &wall)); /* the wall's size: kept */
			assert_true(wall.rgba == kept);
			OK(sg_image_compare(&wall, &ref, 0, &nd, &md));
			assert_int_equal(nd, 0);
		}
		OK(sg_wall_stats_get(w, &st));
		assert_int_equal(st.frames, 1);
		assert_int_equal(st.local_tiles, 4);
		assert_int_equal(st.seq, sg_read_seq(s));
		sg_image_free(&wall);
		OK(sg_wall_destroy(w));
	}
	sg_image_free(&ref);
	OK(sg_scene_destroy(s));
}

struct writer { sg_scene *s; sg_node root; atomic_int stop; long commits; };

static void colour(long k, float rgba[4])
{
	rgba[0] = (float)(20 + k % 200) / 255;
	rgba[1] = (float)(20 + (k * 7) % 200) / 255;
	rgba[2] = (float)(20 + (k * 13) % 200) / 255;
	rgba[3] = 1;
}

static void *writer_main(void *arg)
{
	struct writer *wr = arg;
	while (!atomic_load(&wr->stop)) {
		float c[4];
		colour(++wr->commits, c);
		if (sg_node_set_background(wr->s, wr->root, c) != SG_OK)
			break;
	}
	return NULL;
}

/* Every tile of a frame shows the same background, i.e. the same commit,
 * while a writer changes it as fast as it can. */
static void test_wall_frame_accurate(void **state)
{
	sg_scene *s;
	sg_wall_config wc;
	sg_wall *w;
	sg_image im = {0};
	struct writer wr = {0};
	pthread_t th;
	int f, mode, t;
	long distinct = 0;
	(void)state;
	OK(sg_scene_create(NULL, &s));
	wr.s = s;
	wr.root = build(s);
	for (mode = SG_MODE_SERIAL; mode < SG_MODE_COUNT; mode++) {
		unsigned char last[4] = {0};
		sg_wall_config_default(&wc, 2, 2, 48, 32);
		wc.pipe.mode = (sg_mode)mode;
		OK(sg_wall_create(s, &wc, &w));
		atomic_store(&wr.stop, 0);
		pthread_create(&th, NULL, writer_main, &wr);
		for (f = 0; f < 30; f++) {
			OK(sg_wall_frame(w, wr.root));
			if (sg_wall_read_image(w, &im) != SG_OK)
				continue;
			for (t = 1; t < 4; t++) {
				/* each tile's outer corner: background, never a box */
				const unsigned char *a = sgt_px(&im, 0, 0), *b = sgt_px(&im, (t % 2) * 95, (t / 2) * 63);
				if (memcmp(a, b, 3))
					fail_msg("mode %d frame %d: tile %d shows another version (%u,%u,%u vs %u,%u,%u)",
					         mode, f, t, a[0], a[1], a[2], b[0], b[1], b[2]);
			}
			distinct += memcmp(last, sgt_px(&im, 0, 0), 3) != 0;
			memcpy(last, sgt_px(&im, 0, 0), 3);
			sg_image_free(&im);
		}
		atomic_store(&wr.stop, 1);
		pthread_join(th, NULL);
		OK(sg_wall_destroy(w));
	}
	assert_true(distinct > 10); /* the writer really overlapped the frames */
	OK(sg_scene_destroy(s));
}

static void *destroy_elsewhere(void *w) { return (void *)(intptr_t)sg_wall_destroy(w); }

static void test_wall_bad_use(void **state)
{
	sg_scene *s;
	sg_wall_config wc;
	sg_wall *w;
	sg_node root;
	pthread_t th;
	void *ret;
	(void)state;
	OK(sg_scene_create(NULL, &s));
	root = build(s);
	sg_wall_config_default(&wc, 0, 2, 32, 32);
	assert_int_equal(sg_wall_create(s, &wc, &w), SG_EINVAL);
	sg_wall_config_default(&wc, 2, 1, 32, 32);
	assert_int_equal(sg_wall_create(NULL, &wc, &w), SG_EINVAL);
	wc.pipe.stereo = SG_STEREO_PAIR;
	assert_int_equal(sg_wall_create(s, &wc, &w), SG_EINVAL);
	wc.pipe.stereo = SG_STEREO_MONO;
	OK(sg_wall_create(s, &wc, &w));
	pthread_create(&th, NULL, destroy_elsewhere, w);
	pthread_join(th, &ret);
	assert_int_equal((intptr_t)ret, SG_ETHREAD);
	OK(sg_txn_begin(s));
	assert_int_equal(sg_wall_frame(w, root), SG_ESTATE);
	OK(sg_txn_abort(s));
	assert_int_equal(sg_wall_frame(w, (sg_node){12345}), SG_ESTALE);
	OK(sg_wall_destroy(w));
	OK(sg_wall_destroy(NULL));
	OK(sg_scene_destroy(s));
}

/* Sizes that overflowed int (cols * rows: 65536 x 65536 was a wall of 0
 * tiles, 46341 x 46341 a negative count) and walls wider than a display:
 * each refused, with nothing made. */
static void test_wall_sizes_checked(void **state)
{
	static const int g[][4] = {
		{65536, 65536, 32, 32}, {46341, 46341, 32, 32}, {65536, 1, 32, 32}, {1, 65536, 32, 32},
		{257, 1, 32, 32},       {16, 17, 32, 32},       {16, 1, 8192, 32},  {1, 9, 32, 8192},
		{INT32_MAX, 2, 1, 1},   {2, 2, 8193, 8},        {2, 2, 0, 8},
	};
	sg_scene *s;
	sg_wall_config wc;
	sg_wall *w = NULL;
	size_t i;
	(void)state;
	OK(sg_scene_create(NULL, &s));
	for (i = 0; i < sizeof g / sizeof g[0]; i++) {
		sg_wall_config_default(&wc, g[i][0], g[i][1], g[i][2], g[i][3]);
		if (sg_wall_create(s, &wc, &w) != SG_EINVAL)
			fail_msg("%dx%d tiles of %dx%d accepted", g[i][0], g[i][1], g[i][2], g[i][3]);
		assert_non_null(strstr(sg_errmsg(), "geometry"));
		assert_null(w);
	}
	sg_wall_config_default(&wc, 1, 2, 8192, 32); /* as wide as a tile may be */
	OK(sg_wall_create(s, &wc, &w));
	OK(sg_wall_destroy(w));
	OK(sg_scene_destroy(s));
}

/* Errors raised in the tiles' threads carry their message to the caller
 * (sg_errmsg() is per thread): a bad mode in the pipe config, a null,
 * stale or foreign root.  Each case is preceded by another error, so a
 * stale message cannot pass. */
static void test_wall_tile_errors_have_messages(void **state)
{
	sg_scene *s, *other;
	sg_wall_config wc;
	sg_wall *w = NULL;
	sg_node root, foreign, gone;
	sg_node bad[3];
	int i;
	(void)state;
	OK(sg_scene_create(NULL, &s));
	OK(sg_scene_create(NULL, &other));
	root = build(s);
	OK(sg_node_create(other, &foreign));
	OK(sg_node_create(s, &gone));
	OK(sg_node_destroy(s, gone));
	sg_wall_config_default(&wc, 2, 1, 32, 32);
	wc.pipe.mode = (sg_mode)42;
	assert_int_equal(sg_wall_create(NULL, &wc, &w), SG_EINVAL); /* "NULL argument" */
	assert_int_equal(sg_wall_create(s, &wc, &w), SG_EINVAL);
	assert_non_null(strstr(sg_errmsg(), "sg_pipe_create"));
	wc.pipe.mode = SG_MODE_MULTISTAGE;
	OK(sg_wall_create(s, &wc, &w));
	bad[0] = SG_NULL_NODE;
	bad[1] = gone;
	bad[2] = foreign;
	for (i = 0; i < 3; i++) {
		assert_int_equal(sg_wall_read_image(NULL, NULL), SG_EINVAL);
		assert_int_equal(sg_wall_frame(w, bad[i]), SG_ESTALE);
		if (!strstr(sg_errmsg(), "root"))
			fail_msg("root %d: message '%s'", i, sg_errmsg());
	}
	OK(sg_wall_frame(w, root));
	OK(sg_wall_destroy(w));
	OK(sg_scene_destroy(other));
	OK(sg_scene_destroy(s));
}

/* In the latency modes a pipe's frame call completes the previous frame's
 * image.  The wall said the seq of the frame just started while showing
 * the one before, answered SG_OK with an all-zero image after the first
 * frame, and its flush left the last frame in the pipes.  Now: the seq is
 * the one the image shows (as a plain pipe's), SG_ENOENT until there is
 * an image, and sg_wall_flush completes the frame in flight. */
static void test_wall_latency_modes_seq(void **state)
{
	static const sg_mode modes[] = {SG_MODE_MULTISTAGE_PARALLEL, SG_MODE_VIEW_PARALLEL};
	static const float red[4] = {1, 0, 0, 1}, blue[4] = {0, 0, 1, 1};
	sg_scene *s;
	sg_node root;
	size_t m;
	(void)state;
	OK(sg_scene_create(NULL, &s));
	root = build(s);
	for (m = 0; m < sizeof modes / sizeof modes[0]; m++) {
		sg_wall_config wc;
		sg_wall *w;
		sg_wall_stats st;
		sg_pipe_stats ps;
		sg_pipe *p;
		sg_image im = {0};
		uint64_t seq_red, seq_blue;
		int tiles;
		for (tiles = 1; tiles <= 2; tiles++) { /* one tile runs in the caller's thread */
			sg_wall_config_default(&wc, tiles, 1, 48, 32);
			wc.pipe.mode = modes[m];
			OK(sg_wall_create(s, &wc, &w));
			OK(sg_pipe_create(s, &wc.pipe, &p));
			OK(sg_node_set_background(s, root, red));
			seq_red = sg_read_seq(s);
			OK(sg_wall_frame(w, root));
			OK(sg_pipe_frame(p, root));
			assert_int_equal(sg_wall_read_image(w, &im), SG_ENOENT);
			assert_int_equal(sg_pipe_read_image(p, 0, &im), SG_ENOENT);
			OK(sg_node_set_background(s, root, blue));
			seq_blue = sg_read_seq(s);
			OK(sg_wall_frame(w, root));
			OK(sg_pipe_frame(p, root));
			OK(sg_wall_stats_get(w, &st));
			OK(sg_pipe_stats_get(p, &ps));
			assert_int_equal(ps.seq, seq_red);
			assert_int_equal(st.seq, seq_red); /* as the pipe: the image's */
			OK(sg_wall_read_image(w, &im));
			assert_true(sgt_px(&im, 0, 0)[0] > 200 && sgt_px(&im, 0, 0)[2] < 50);
			sg_image_free(&im);
			OK(sg_wall_flush(w));
			OK(sg_wall_stats_get(w, &st));
			assert_int_equal(st.seq, seq_blue);
			OK(sg_wall_read_image(w, &im));
			assert_true(sgt_px(&im, 0, 0)[2] > 200 && sgt_px(&im, 0, 0)[0] < 50);
			sg_image_free(&im);
			OK(sg_wall_flush(w)); /* nothing left: the same image */
			OK(sg_wall_stats_get(w, &st));
			assert_int_equal(st.seq, seq_blue);
			OK(sg_pipe_destroy(p));
			OK(sg_wall_destroy(w));
		}
	}
	OK(sg_scene_destroy(s));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_wall_is_its_tiles),
		cmocka_unit_test(test_wall_frame_accurate),
		cmocka_unit_test(test_wall_bad_use),
		cmocka_unit_test(test_wall_sizes_checked),
		cmocka_unit_test(test_wall_tile_errors_have_messages),
		cmocka_unit_test(test_wall_latency_modes_seq),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
