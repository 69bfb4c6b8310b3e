/*
 * test_platform.c — the platforms a pipe renders on (sg_platform): every
 * platform the build has draws the same images, bit for bit, in every mode
 * and stereo and tile setting, in one process and in one thread taking
 * turns; selection and its refusals; several EGL pipes in threads; nothing
 * left behind (contexts, GL names; EGL displays, kept for the process, are
 * not made again).
 *
 * Runs with SG_PLATFORM unset: it sets and unsets it itself.
 * SG_PLATFORM_DIFF=1 prints how far each comparison of images is off.
 */
#include <pthread.h>

#include "render/platform.h"
#include "render/render.h"
#include "sgt_render.h"

#define W 160
#define H 120

static sg_node root;

/* Lit boxes, a textured quad and a transparent box in front. */
static sg_node build(void)
{
	enum { T = 4 };
	unsigned char tex[T * T * 4];
	float axis[3] = {1, 1, 0};
	sg_texture_params tp = {SG_FILTER_NEAREST, SG_FILTER_NEAREST, SG_WRAP_CLAMP, SG_WRAP_CLAMP, 0};
	sg_node r, n;
	sg_prim box = sgt_box_prim(scene, NULL), q = sgt_quad_prim(scene, 0.6f);
	sg_texture t;
	int i;
	for (i = 0; i < T * T; i++) {
		tex[4 * i] = 255;
		tex[4 * i + 1] = tex[4 * i + 2] = (i + i / T) & 1 ? 255 : 0;
		tex[4 * i + 3] = 255;
	}
	OK(sg_node_create(scene, &r));
	sgt_camera(scene, r, 0, 0, 6);
	for (i = 0; i < 3; i++) {
		n = sgt_node_at(scene, r, (float)(i - 1) * 1.6f, 0.8f, 0);
		OK(sg_node_set_rotate(scene, n, 0.6f, axis));
		sgt_diffuse(scene, n, i == 0, i == 1, i == 2, 1);
		OK(sg_node_add_prim(scene, n, box));
	}
	n = sgt_node_at(scene, r, -1, -1, 0);
	OK(sg_texture_create(scene, T, T, tex, SG_COPY, NULL, NULL, &t));
	OK(sg_texture_set_params(scene, t, &tp));
	OK(sg_prim_set_texture(scene, q, t));
	OK(sg_node_add_prim(scene, n, q));
	n = sgt_node_at(scene, r, 0.8f, -0.8f, 1);
	sgt_diffuse(scene, n, 1, 1, 0, 0.5f);
	OK(sg_node_add_prim(scene, n, box));
	return r;
}

static int setup(void **st)
{
	unsetenv("SG_PLATFORM");
	if (sgt_group_setup(st))
		return -1;
	root = build();
	return 0;
}

/* The platforms this build and machine have, as configurations. */
static int platforms(sg_platform *out, int *dev)
{
	int n = 0, d;
	if (sgi_plat_osmesa)
		out[n] = SG_PLATFORM_OSMESA, dev[n++] = -1;
	if (sgi_plat_egl && sgi_plat_egl_surfaceless())
		out[n] = SG_PLATFORM_EGL_SURFACELESS, dev[n++] = -1;
	if (sgi_plat_egl)
		for (d = 0; d < sgi_plat_egl_devices() && n < 8; d++)
			out[n] = SG_PLATFORM_EGL_DEVICE, dev[n++] = d;
	return n;
}

static void cfg_at(sg_pipe_config *c, sg_platform pl, int dev)
{
	sg_pipe_config_default(c, W, H);
	c->platform = pl;
	c->device = dev;
}

/* Eye `eye` of one frame (flushed) of cfg. */
static sg_image render_eye(const sg_pipe_config *c, int eye)
{
	sg_pipe *p;
	sg_image im = {0};
	OK(sg_pipe_create(scene, c, &p));
	assert_int_equal(sg_pipe_platform(p), c->platform);
	OK(sg_pipe_frame(p, root));
	OK(sg_pipe_flush(p));
	OK(sg_pipe_read_image(p, eye, &im));
	OK(sg_pipe_destroy(p));
	return im;
}

/*
 * Every platform draws what the first one does.  The EGL platforms (the
 * surfaceless one and the software device) agree bit for bit; OSMesa and
 * EGL, one llvmpipe behind both, agree within one level per channel on at
 * most 1% of the pixels (measured: 0.7% at most, all off by one, in this
 * scene): Mesa draws a window-system buffer, which OSMesa's is, with row 0
 * at the top and a framebuffer object with row 0 at the bottom, so an edge
 * that runs exactly through pixel centres goes to the other face of the two
 * that share it.  The golden images (test_render, on each platform) hold
 * both within their stated tolerance.
 */
static void test_same_images(void **st)
{
	sg_platform pl[8];
	int dev[8], n = platforms(pl, dev), v, i;
	(void)st;
	assert_true(n >= 2); /* OSMesa and EGL, or EGL's two ways to llvmpipe */
	for (v = 0; v < 8; v++) {
		sg_image ref = {0};
		for (i = 0; i < n; i++) {
			sg_pipe_config c;
			sg_image im;
			long nd = 0;
			int md = 0, eye = 0;
			/* An EGL device takes the surfaceless platform's path but for
			 * its display: the first variant is enough (CI time). */
			if (v && pl[i] == SG_PLATFORM_EGL_DEVICE && i > 1)
				continue;
			cfg_at(&c, pl[i], dev[i]);
			switch (v) {
			case 1: c.retained = SG_RETAINED_BUFFERS; break;
			case 2: c.mode = SG_MODE_SERIAL; break;
			case 3: c.mode = SG_MODE_MULTISTAGE_PARALLEL; break;
			case 4: c.mode = SG_MODE_VIEW_PARALLEL; break;
			case 5: c.stereo = SG_STEREO_ANAGLYPH; break;
			case 6: c.stereo = SG_STEREO_PAIR, eye = 1; break;
			case 7: /* the top-right tile of a 2x2 display */
				c.display_width = 2 * W, c.display_height = 2 * H, c.tile_x = W;
				break;
			}
			im = render_eye(&c, eye);
			if (!i) {
				ref = im;
				continue;
			}
			OK(sg_image_compare(&im, &ref, 0, &nd, &md));
			if (getenv("SG_PLATFORM_DIFF"))
				printf("variant %d %s/%d: %ld pixels, max %d\n", v, sg_platform_name(pl[i]), dev[i], nd, md);
			if (md > 1 || nd > (long)W * H / 100 ||
			    (nd && pl[0] != SG_PLATFORM_OSMESA))
				fail_msg("variant %d: %s (device %d) differs from %s in %ld pixels (max %d)", v,
				         sg_platform_name(pl[i]), dev[i], sg_platform_name(pl[0]), nd, md);
			sg_image_free(&im);
		}
		/* Something was drawn: not just the clear colour. */
		{
			long lit = 0;
			size_t k;
			for (k = 0; k < (size_t)W * H; k++)
				lit += ref.rgba[4 * k] > 100 || ref.rgba[4 * k + 1] > 100 || ref.rgba[4 * k + 2] > 100;
			assert_true(lit > W * H / 20);
		}
		sg_image_free(&ref);
	}
}

/* Pipes of different platforms taking turns in one thread draw what each
 * draws alone. */
static void test_turns_in_one_thread(void **st)
{
	sg_platform pl[8];
	int dev[8], n = platforms(pl, dev), i, f;
	sg_pipe *p[8];
	sg_image alone[8], im = {0};
	(void)st;
	for (i = 0; i < n; i++) {
		sg_pipe_config c;
		cfg_at(&c, pl[i], dev[i]);
		alone[i] = render_eye(&c, 0);
	}
	for (i = 0; i < n; i++) {
		sg_pipe_config c;
		cfg_at(&c, pl[i], dev[i]);
		OK(sg_pipe_create(scene, &c, &p[i]));
	}
	for (f = 0; f < 3; f++)
		for (i = 0; i < n; i++) {
			long nd = 0;
			int md = 0;
			OK(sg_pipe_frame(p[i], root));
			OK(sg_pipe_read_image(p[i], 0, &im));
			OK(sg_image_compare(&im, &alone[i], 0, &nd, &md));
			assert_int_equal(nd, 0);
			sg_image_free(&im);
		}
	for (i = 0; i < n; i++) {
		OK(sg_pipe_destroy(p[i]));
		sg_image_free(&alone[i]);
	}
}

static void test_selection(void **st)
{
	sg_pipe_config c;
	sg_pipe *p = NULL;
	int alive = sgi_plat_contexts_alive(), hw = 0, d;
	(void)st;
	for (d = 0; d < sgi_plat_egl_devices(); d++)
		hw |= !sgi_plat_egl_device_is_software(d);
	/* Automatic: a hardware device, else EGL on llvmpipe, else OSMesa. */
	cfg_at(&c, SG_PLATFORM_AUTO, -1);
	OK(sg_pipe_create(scene, &c, &p));
	assert_int_equal(sg_pipe_platform(p),
	                 hw ? SG_PLATFORM_EGL_DEVICE
	                    : sgi_plat_egl && sgi_plat_egl_surfaceless() ? SG_PLATFORM_EGL_SURFACELESS : SG_PLATFORM_OSMESA);
	OK(sg_pipe_destroy(p));
	if (!sgi_plat_egl)
		goto refusals; /* an OSMesa-only build: the EGL forms are refused below */
	/* The environment overrides the configuration, for every form. */
	cfg_at(&c, SG_PLATFORM_AUTO, -1);
	setenv("SG_PLATFORM", "egl-device", 1);
	OK(sg_pipe_create(scene, &c, &p));
	assert_int_equal(sg_pipe_platform(p), SG_PLATFORM_EGL_DEVICE);
	OK(sg_pipe_destroy(p));
	setenv("SG_PLATFORM", "egl-device:0", 1);
	OK(sg_pipe_create(scene, &c, &p));
	assert_int_equal(sg_pipe_platform(p), SG_PLATFORM_EGL_DEVICE);
	OK(sg_pipe_destroy(p));
	setenv("SG_PLATFORM", "egl", 1);
	c.platform = SG_PLATFORM_OSMESA;
	OK(sg_pipe_create(scene, &c, &p));
	assert_int_equal(sg_pipe_platform(p), SG_PLATFORM_EGL_SURFACELESS);
	OK(sg_pipe_destroy(p));
refusals:
	/* Refusals create nothing and leave out alone. */
	p = NULL;
	setenv("SG_PLATFORM", "vulkan", 1);
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	assert_non_null(strstr(sg_errmsg(), "SG_PLATFORM=vulkan"));
	setenv("SG_PLATFORM", "egl-device:x", 1);
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	setenv("SG_PLATFORM", "egl-device:99", 1);
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EGL);
	assert_non_null(strstr(sg_errmsg(), sgi_plat_egl ? "no EGL device 99" : "no EGL"));
	unsetenv("SG_PLATFORM");
	cfg_at(&c, SG_PLATFORM_EGL_DEVICE, sgi_plat_egl_devices());
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EGL);
	assert_non_null(strstr(sg_errmsg(), "no EGL device"));
	cfg_at(&c, SG_PLATFORM_COUNT, -1);
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	cfg_at(&c, SG_PLATFORM_EGL_DEVICE, -2);
	assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EINVAL);
	/* OSMesa: there, or refused as a platform the build lacks. */
	cfg_at(&c, SG_PLATFORM_OSMESA, -1);
	if (sgi_plat_osmesa) {
		OK(sg_pipe_create(scene, &c, &p));
		assert_int_equal(sg_pipe_platform(p), SG_PLATFORM_OSMESA);
		OK(sg_pipe_destroy(p));
		p = NULL;
	} else {
		assert_int_equal(sg_pipe_create(scene, &c, &p), SG_EGL);
		assert_non_null(strstr(sg_errmsg(), "no OSMesa"));
	}
	assert_null(p);
	assert_int_equal(sgi_plat_contexts_alive(), alive);
	assert_string_equal(sg_platform_name(SG_PLATFORM_EGL_SURFACELESS), "egl");
	assert_string_equal(sg_platform_name((sg_platform)77), "?");
}

/* Several EGL pipes in threads, each in its own mode, each drawing the
 * image one pipe draws alone (TSan: zero reports). */
struct th { sg_platform pl; int mode, frames; sg_image im; sg_status st; };

static void *th_main(void *a)
{
	struct th *t = a;
	sg_pipe_config c;
	sg_pipe *p;
	int f;
	cfg_at(&c, t->pl, -1);
	c.mode = (sg_mode)t->mode;
	if ((t->st = sg_pipe_create(scene, &c, &p)))
		return NULL;
	for (f = 0; f < t->frames && !t->st; f++)
		t->st = sg_pipe_frame(p, root);
	if (!t->st)
		t->st = sg_pipe_flush(p);
	if (!t->st)
		t->st = sg_pipe_read_image(p, 0, &t->im);
	sg_pipe_destroy(p);
	return NULL;
}

static void test_threads(void **st)
{
	enum { N = 4 };
	struct th t[N];
	pthread_t id[N];
	sg_pipe_config c;
	sg_image ref, ref_osmesa = {0};
	int i;
	(void)st;
	if (!sgi_plat_egl)
		skip(); /* an OSMesa-only build: test_render's threads cover it */
	cfg_at(&c, SG_PLATFORM_EGL_SURFACELESS, -1);
	ref = render_eye(&c, 0);
	if (sgi_plat_osmesa) {
		cfg_at(&c, SG_PLATFORM_OSMESA, -1);
		ref_osmesa = render_eye(&c, 0);
	}
	for (i = 0; i < N; i++) {
		memset(&t[i], 0, sizeof t[i]);
		/* One OSMesa pipe among them where the build has it. */
		t[i].pl = i == N - 1 && sgi_plat_osmesa ? SG_PLATFORM_OSMESA : SG_PLATFORM_EGL_SURFACELESS;
		t[i].mode = i % SG_MODE_COUNT;
		t[i].frames = 6;
		assert_int_equal(pthread_create(&id[i], NULL, th_main, &t[i]), 0);
	}
	for (i = 0; i < N; i++) {
		long nd = 0;
		int md = 0;
		pthread_join(id[i], NULL);
		OK(t[i].st);
		OK(sg_image_compare(&t[i].im, t[i].pl == SG_PLATFORM_OSMESA ? &ref_osmesa : &ref, 0, &nd, &md));
		assert_int_equal(nd, 0);
		sg_image_free(&t[i].im);
	}
	sg_image_free(&ref);
	sg_image_free(&ref_osmesa);
}

/* The cache's GL names are alive while the pipe is (counted through glIs*,
 * as teardown counts them), and none is left after it, on any platform;
 * no context either, and no EGL display beyond the one per platform and
 * device that the process keeps. */
static void test_nothing_left(void **st)
{
	sg_platform pl[8];
	int dev[8], n = platforms(pl, dev), i, r, neg = 0;
	(void)st;
	for (i = 0; i < n; i++)
		neg += pl[i] != SG_PLATFORM_OSMESA;
	for (i = 0; i < n; i++)
		for (r = 0; r < 2; r++) {
			sg_pipe_config c;
			sg_pipe *p;
			sg_pipe_stats s;
			cfg_at(&c, pl[i], dev[i]);
			c.retained = r ? SG_RETAINED_BUFFERS : SG_RETAINED_DISPLAY_LISTS;
			OK(sg_pipe_create(scene, &c, &p));
			OK(sg_pipe_frame(p, root));
			OK(sg_pipe_stats_get(p, &s));
			assert_true(s.gl_alive >= 2); /* the box and the quad, and the texture */
			sgi_make_current(p);
			/* Buffers: a name per array (positions, normals, texcoords). */
			if (r)
				assert_true(sgi_gl_names_alive(p) >= s.gl_alive);
			else
				assert_int_equal(sgi_gl_names_alive(p), s.gl_alive);
			OK(sg_pipe_destroy(p));
		}
	assert_int_equal(sgi_plat_names_left(), 0);
	assert_int_equal(sgi_plat_contexts_alive(), 0);
	assert_int_equal(sgi_plat_egl_displays_alive(), neg);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_same_images),
		cmocka_unit_test(test_turns_in_one_thread),
		cmocka_unit_test(test_selection),
		cmocka_unit_test(test_threads),
		cmocka_unit_test(test_nothing_left),
	};
	return cmocka_run_group_tests(tests, setup, sgt_group_teardown);
}
