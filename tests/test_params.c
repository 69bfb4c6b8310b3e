/*
 * test_params.c — sg/params.h: cameras, lights, background, fog, clip
 * planes, render properties and callbacks.  Setters copy their argument,
 * NULL clears, malformed arguments are SG_EINVAL and change nothing.
 *
 * Most of these have no public getter (the renderer reads them), so the
 * test reads the committed version through the core's reader path
 * (internal.h), inside a reader section, and copies what it needs.
 */
#include "sgt.h"
#include "internal.h"
#include "props_intern.h"

struct seen {
	int has_params;
	struct sgi_params p;
	sg_view_cb_t view_pre, view_post;
	void *view_user;
	sg_render_cb_t render_pre, render_post;
	void *render_user;
	sg_switch_cb_t switch_cb;
	void *switch_user;
};

static struct seen peek(sg_scene *s, sg_node n)
{
	struct seen r;
	uint64_t snap = sgi_core_read_begin(s);
	const struct sgi_node_ver *v =
		(const struct sgi_node_ver *)sgi_read_ver(s, SGI_K_NODE, sgi_handle_idx(n.id), snap);
	memset(&r, 0, sizeof r);
	assert_non_null(v);
	if (v->params) {
		r.has_params = 1;
		r.p = *v->params;
	}
	r.view_pre = sgi_node_ext(v)->view_pre;
	r.view_post = sgi_node_ext(v)->view_post;
	r.view_user = sgi_node_ext(v)->view_user;
	r.render_pre = sgi_node_ext(v)->render_pre;
	r.render_post = sgi_node_ext(v)->render_post;
	r.render_user = sgi_node_ext(v)->render_user;
	r.switch_cb = sgi_node_ext(v)->switch_cb;
	r.switch_user = sgi_node_ext(v)->switch_user;
	sgi_core_read_end(s);
	return r;
}

static uint32_t has(sg_scene *s, sg_node n)
{
	struct seen r = peek(s, n);
	return r.has_params ? r.p.has : 0;
}

static sg_camera3d good_cam(void)
{
	sg_camera3d c;
	memset(&c, 0, sizeof c);
	c.eye[2] = 5;
	c.up[1] = 1;
	c.projection = SG_PERSPECTIVE;
	c.fovy_deg = 45;
	c.znear = 0.1f;
	c.zfar = 100;
	return c;
}

static void test_camera3d(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_camera3d c = good_cam(), out, bad, keep;
	OK(sg_node_create(s, &n));
	EXPECT(SG_ENOENT, sg_node_get_camera3d(s, n, &out));
	assert_non_null(strstr(sg_errmsg(), "no 3D camera"));
	OK(sg_node_set_camera3d(s, n, &c));
	c.eye[2] = 99; /* copied: the caller's struct is not kept */
	OK(sg_node_get_camera3d(s, n, &out));
	assert_true(out.eye[2] == 5);
	assert_true(has(s, n) & SGI_HAS_CAM3D);
	c = good_cam();
	c.projection = SG_ORTHOGRAPHIC;
	c.ortho_height = 4;
	c.aspect = 1.5f;
	c.eye_sep = 0.1f;
	c.focal = 3;
	OK(sg_node_set_camera3d(s, n, &c));
	OK(sg_node_get_camera3d(s, n, &out));
	assert_memory_equal(&out, &c, sizeof c);
	keep = out;
	/* Every malformed field. */
	{
		int i;
		for (i = 0; i < 20; i++) {
			bad = good_cam();
			switch (i) {
			case 0: bad.eye[0] = NAN; break;
			case 1: bad.at[1] = INFINITY; break;
			case 2: bad.up[2] = NAN; break;
			case 3: bad.projection = (sg_projection)7; break;
			case 4: bad.znear = 0; break;
			case 5: bad.zfar = bad.znear; break;
			case 6: bad.zfar = INFINITY; break;
			case 7: memcpy(bad.at, bad.eye, sizeof bad.at); break; /* no view direction */
			case 8: bad.fovy_deg = 0; break;
			case 9: bad.fovy_deg = 180; break;
			case 10: bad.projection = SG_ORTHOGRAPHIC; bad.ortho_height = 0; break;
			case 11: bad.aspect = -1; break;
			case 12: bad.eye_sep = -0.1f; break;
			case 13: bad.focal = NAN; break;
			case 14: bad.znear = NAN; break;
			case 15: bad.aspect = NAN; break;
			/* Non-finite values that pass a plain range test. */
			case 16: bad.aspect = INFINITY; break;
			case 17: bad.eye_sep = INFINITY; break;
			case 18: bad.focal = INFINITY; break;
			case 19: bad.projection = SG_ORTHOGRAPHIC; bad.ortho_height = INFINITY; break;
			}
			EXPECT(SG_EINVAL, sg_node_set_camera3d(s, n, &bad));
		}
	}
	OK(sg_node_get_camera3d(s, n, &out));
	assert_memory_equal(&out, &keep, sizeof keep);
	EXPECT(SG_EINVAL, sg_node_get_camera3d(s, n, NULL));
	EXPECT(SG_ESTALE, sg_node_get_camera3d(s, SG_NULL_NODE, &out));
	EXPECT(SG_ESTALE, sg_node_set_camera3d(s, SG_NULL_NODE, &c));
	EXPECT(SG_EINVAL, sg_node_set_camera3d(NULL, n, &c));
	EXPECT(SG_EINVAL, sg_node_get_camera3d(NULL, n, &out));
	/* NULL clears, and out is left alone by the ENOENT. */
	OK(sg_node_set_camera3d(s, n, NULL));
	memset(&out, 0x3c, sizeof out);
	keep = out;
	EXPECT(SG_ENOENT, sg_node_get_camera3d(s, n, &out));
	assert_memory_equal(&out, &keep, sizeof out);
	assert_false(has(s, n) & SGI_HAS_CAM3D);
	OK(sg_node_destroy(s, n));
}

static void test_camera2d_background_fog(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_camera2d c2 = {-1, 1, -2, 2};
	float bg[4] = {0.1f, 0.2f, 0.3f, 1};
	sg_fog f = {SG_FOG_EXP, 1, 10, 0.5f, {1, 1, 1, 1}};
	struct seen r;
	OK(sg_node_create(s, &n));
	OK(sg_node_set_camera2d(s, n, &c2));
	OK(sg_node_set_background(s, n, bg));
	OK(sg_node_set_fog(s, n, &f));
	r = peek(s, n);
	assert_true(r.p.has == (SGI_HAS_CAM2D | SGI_HAS_BG | SGI_HAS_FOG));
	assert_memory_equal(&r.p.cam2d, &c2, sizeof c2);
	assert_memory_equal(r.p.background, bg, sizeof bg);
	assert_memory_equal(&r.p.fog, &f, sizeof f);
	/* Refusals. */
	EXPECT(SG_EINVAL, sg_node_set_camera2d(s, n, &(sg_camera2d){1, 1, 0, 1}));
	EXPECT(SG_EINVAL, sg_node_set_camera2d(s, n, &(sg_camera2d){0, 1, 2, 1}));
	EXPECT(SG_EINVAL, sg_node_set_camera2d(s, n, &(sg_camera2d){0, NAN, 0, 1}));
	EXPECT(SG_EINVAL, sg_node_set_camera2d(s, n, &(sg_camera2d){-INFINITY, 1, 0, 1}));
	EXPECT(SG_EINVAL, sg_node_set_background(s, n, (float[4]){0, NAN, 0, 1}));
	EXPECT(SG_EINVAL, sg_node_set_fog(s, n, &(sg_fog){(sg_fog_mode)3, 1, 10, 0.5f, {0}}));
	EXPECT(SG_EINVAL, sg_node_set_fog(s, n, &(sg_fog){SG_FOG_LINEAR, NAN, 10, 0.5f, {0}}));
	EXPECT(SG_EINVAL, sg_node_set_fog(s, n, &(sg_fog){SG_FOG_LINEAR, 1, INFINITY, 0.5f, {0}}));
	EXPECT(SG_EINVAL, sg_node_set_fog(s, n, &(sg_fog){SG_FOG_EXP2, 1, 10, -1, {0}}));
	EXPECT(SG_EINVAL, sg_node_set_fog(s, n, &(sg_fog){SG_FOG_EXP2, 1, 10, NAN, {0}}));
	EXPECT(SG_EINVAL, sg_node_set_fog(s, n, &(sg_fog){SG_FOG_EXP2, 1, 10, INFINITY, {0}}));
	EXPECT(SG_EINVAL, sg_node_set_fog(s, n, &(sg_fog){SG_FOG_EXP, 1, 10, 0.5f, {0, NAN, 0, 1}}));
	EXPECT(SG_ESTALE, sg_node_set_camera2d(s, SG_NULL_NODE, &c2));
	EXPECT(SG_ESTALE, sg_node_set_background(s, SG_NULL_NODE, bg));
	EXPECT(SG_ESTALE, sg_node_set_fog(s, SG_NULL_NODE, &f));
	EXPECT(SG_EINVAL, sg_node_set_camera2d(NULL, n, &c2));
	EXPECT(SG_EINVAL, sg_node_set_background(NULL, n, bg));
	EXPECT(SG_EINVAL, sg_node_set_fog(NULL, n, &f));
	{
		struct seen r2 = peek(s, n);
		assert_memory_equal(&r2.p, &r.p, sizeof r.p);
	}
	/* Clearing each leaves the others. */
	OK(sg_node_set_background(s, n, NULL));
	assert_int_equal(has(s, n), SGI_HAS_CAM2D | SGI_HAS_FOG);
	OK(sg_node_set_fog(s, n, NULL));
	OK(sg_node_set_camera2d(s, n, NULL));
	assert_int_equal(has(s, n), 0);
	OK(sg_node_destroy(s, n));
}

static void test_lights_clip(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_light l;
	float plane[4] = {0, 1, 0, -2};
	struct seen r;
	int i;
	memset(&l, 0, sizeof l);
	l.type = SG_LIGHT_POINT;
	l.position[1] = 3;
	l.diffuse[0] = 1;
	OK(sg_node_create(s, &n));
	OK(sg_node_set_light(s, n, 0, &l));
	OK(sg_node_set_light(s, n, SG_MAX_LIGHTS - 1, &l));
	OK(sg_node_set_clip_plane(s, n, SG_MAX_CLIP_PLANES - 1, plane));
	r = peek(s, n);
	assert_true(r.p.has & SGI_HAS_LIGHTS);
	assert_true(r.p.has & SGI_HAS_CLIP);
	for (i = 0; i < SG_MAX_LIGHTS; i++)
		assert_int_equal(r.p.light_on[i], i == 0 || i == SG_MAX_LIGHTS - 1);
	assert_memory_equal(&r.p.lights[0], &l, sizeof l);
	assert_memory_equal(r.p.clip[SG_MAX_CLIP_PLANES - 1], plane, sizeof plane);
	EXPECT(SG_EINVAL, sg_node_set_light(s, n, -1, &l));
	EXPECT(SG_EINVAL, sg_node_set_light(s, n, SG_MAX_LIGHTS, &l));
	EXPECT(SG_EINVAL, sg_node_set_light(s, n, SG_MAX_LIGHTS, NULL));
	l.type = (sg_light_type)9;
	EXPECT(SG_EINVAL, sg_node_set_light(s, n, 1, &l));
	l.type = SG_LIGHT_SPOT;
	l.direction[0] = NAN;
	EXPECT(SG_EINVAL, sg_node_set_light(s, n, 1, &l));
	l.direction[0] = 0;
	l.position[2] = INFINITY;
	EXPECT(SG_EINVAL, sg_node_set_light(s, n, 1, &l));
	l.position[2] = 0;
	/* Every other float of a light must be finite too. */
	for (i = 0; i < 6; i++) {
		sg_light b = l;
		switch (i) {
		case 0: b.ambient[0] = NAN; break;
		case 1: b.diffuse[3] = INFINITY; break;
		case 2: b.specular[1] = NAN; break;
		case 3: b.spot_cutoff_deg = NAN; break;
		case 4: b.spot_exponent = INFINITY; break;
		case 5: b.attenuation[2] = NAN; break;
		}
		EXPECT(SG_EINVAL, sg_node_set_light(s, n, 1, &b));
	}
	EXPECT(SG_EINVAL, sg_node_set_clip_plane(s, n, -1, plane));
	EXPECT(SG_EINVAL, sg_node_set_clip_plane(s, n, SG_MAX_CLIP_PLANES, plane));
	EXPECT(SG_EINVAL, sg_node_set_clip_plane(s, n, 0, (float[4]){0, NAN, 0, 0}));
	EXPECT(SG_ESTALE, sg_node_set_light(s, SG_NULL_NODE, 0, NULL));
	EXPECT(SG_ESTALE, sg_node_set_clip_plane(s, SG_NULL_NODE, 0, NULL));
	EXPECT(SG_EINVAL, sg_node_set_light(NULL, n, 0, NULL));
	EXPECT(SG_EINVAL, sg_node_set_clip_plane(NULL, n, 0, NULL));
	{
		struct seen r2 = peek(s, n);
		assert_memory_equal(&r2.p, &r.p, sizeof r.p);
	}
	/* Turning lights and planes off one at a time; the flag follows. */
	OK(sg_node_set_light(s, n, 0, NULL));
	assert_true(has(s, n) & SGI_HAS_LIGHTS);
	OK(sg_node_set_light(s, n, SG_MAX_LIGHTS - 1, NULL));
	assert_false(has(s, n) & SGI_HAS_LIGHTS);
	OK(sg_node_set_clip_plane(s, n, SG_MAX_CLIP_PLANES - 1, NULL));
	assert_int_equal(has(s, n), 0);
	OK(sg_node_destroy(s, n));
}

/* Parameter blocks are shared between versions: changing one node's block
 * after a clone must not show in the older version (copy-on-write). */
static void test_params_copy_on_write(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_camera3d c = good_cam(), out;
	OK(sg_node_create(s, &n));
	OK(sg_node_set_camera3d(s, n, &c));
	OK(sg_read_begin(s)); /* an old snapshot (rcu) or a barrier (mutex) */
	OK(sg_node_get_camera3d(s, n, &out));
	OK(sg_read_end(s));
	OK(sg_node_set_name(s, n, "renamed")); /* clone shares the block */
	c.fovy_deg = 60;
	OK(sg_node_set_camera3d(s, n, &c));
	OK(sg_node_get_camera3d(s, n, &out));
	assert_true(out.fovy_deg == 60);
	OK(sg_node_set_background(s, n, (float[4]){1, 0, 0, 1}));
	OK(sg_node_get_camera3d(s, n, &out));
	assert_true(out.fovy_deg == 60); /* kept across a different parameter's edit */
	OK(sg_node_destroy(s, n));
}

static void test_props(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_props p, out, keep;
	int i;
	OK(sg_node_create(s, &n));
	OK(sg_node_get_props(s, n, &out));
	assert_int_equal(out.set, 0); /* inherits everything by default */
	memset(&p, 0, sizeof p);
	p.set = SG_PROP_DIFFUSE | SG_PROP_OPACITY | SG_PROP_LINE_WIDTH | SG_PROP_SHADING | SG_PROP_LIGHTING;
	p.diffuse[0] = 0.5f;
	p.opacity = 0.25f;
	p.line_width = 3;
	p.shading = SG_SHADE_FLAT;
	p.lighting = 1;
	OK(sg_node_set_props(s, n, &p));
	OK(sg_node_get_props(s, n, &out));
	assert_memory_equal(&out, &p, sizeof p);
	keep = out;
	for (i = 0; i < 12; i++) {
		sg_props b = p;
		switch (i) {
		case 0: b.set |= 1u << 10; break;
		case 1: b.set |= SG_PROP_OPACITY; b.opacity = 1.5f; break;
		case 2: b.set |= SG_PROP_OPACITY; b.opacity = NAN; break;
		case 3: b.set |= SG_PROP_SHININESS; b.shininess = 129; break;
		case 4: b.set |= SG_PROP_SHININESS; b.shininess = -1; break;
		case 5: b.set |= SG_PROP_LINE_WIDTH; b.line_width = 0; break;
		case 6: b.set |= SG_PROP_POINT_SIZE; b.point_size = 1e5f; break;
		case 7: b.set |= SG_PROP_SHADING; b.shading = (sg_shading)2; break;
		case 8: b.ambient[3] = NAN; break;
		case 9: b.specular[0] = INFINITY; break;
		case 10: b.emission[1] = NAN; break;
		case 11: b.diffuse[2] = -INFINITY; break;
		}
		EXPECT(SG_EINVAL, sg_node_set_props(s, n, &b));
	}
	OK(sg_node_get_props(s, n, &out));
	assert_memory_equal(&out, &keep, sizeof out);
	EXPECT(SG_EINVAL, sg_node_get_props(s, n, NULL));
	EXPECT(SG_ESTALE, sg_node_get_props(s, SG_NULL_NODE, &out));
	EXPECT(SG_ESTALE, sg_node_set_props(s, SG_NULL_NODE, &p));
	EXPECT(SG_EINVAL, sg_node_set_props(NULL, n, &p));
	EXPECT(SG_EINVAL, sg_node_get_props(NULL, n, &out));
	OK(sg_node_set_props(s, n, NULL));
	OK(sg_node_get_props(s, n, &out));
	assert_int_equal(out.set, 0);
	OK(sg_node_destroy(s, n));
}

/* The committed version's props block (internal.h: interned). */
static const struct sgi_props_blk *ver_props(sg_scene *s, sg_node n)
{
	uint64_t snap = sgi_core_read_begin(s);
	const struct sgi_ver *v = sgi_read_ver(s, SGI_K_NODE, sgi_handle_idx(n.id), snap);
	const struct sgi_props_blk *b;
	assert_non_null(v);
	b = SGI_CNODE(v)->props;
	sgi_core_read_end(s);
	return b;
}

static sg_props every_prop(float base)
{
	sg_props p;
	int i;
	memset(&p, 0, sizeof p);
	p.set = SG_PROP_ALL;
	for (i = 0; i < 4; i++) {
		p.ambient[i] = base + 0.01f * (float)i;
		p.diffuse[i] = base + 0.02f * (float)i;
		p.specular[i] = base + 0.03f * (float)i;
		p.emission[i] = base + 0.04f * (float)i;
	}
	p.shininess = 20;
	p.opacity = 0.75f;
	p.line_width = 2;
	p.point_size = 3;
	p.shading = SG_SHADE_FLAT;
	p.lighting = 1;
	return p;
}

/* Props are interned: nodes that set the same share one block, counted
 * by its holders and freed with the last; a packing of every length reads
 * back exact, in and out of transactions, aborted or not; a refused or
 * cleared call leaves no block behind. */
static void test_props_interned(void **state)
{
	sg_scene *s = *state;
	sg_node n, k;
	sg_props two, edge, all = every_prop(0.5f), all2 = every_prop(0.25f), out;
	const float t[3] = {1, 2, 3};
	const struct sgi_props_blk *b;
	uint32_t base;
	OK(sg_scene_quiesce(s));
	base = sgi_props_interned();
	memset(&two, 0, sizeof two);
	two.set = SG_PROP_AMBIENT | SG_PROP_DIFFUSE;
	two.ambient[0] = two.diffuse[1] = 0.5f;
	edge = two;
	edge.set |= SG_PROP_OPACITY;
	edge.opacity = 0.5f;
	OK(sg_node_create(s, &n));
	OK(sg_node_create(s, &k));
	assert_null(ver_props(s, n));
	OK(sg_node_set_props(s, n, &two));
	OK(sg_node_set_props(s, k, &two));
	b = ver_props(s, n);
	assert_non_null(b);
	assert_ptr_equal(ver_props(s, k), b); /* one block for both */
	OK(sg_scene_quiesce(s));
	assert_int_equal(atomic_load(&b->refs), 2);
	assert_int_equal(sgi_props_interned(), base + 1);
	OK(sg_node_set_props(s, k, &edge));
	assert_true(ver_props(s, k) != b);
	assert_true(ver_props(s, k)->opacity == 0.5f);
	OK(sg_node_get_props(s, k, &out));
	assert_memory_equal(&out, &edge, sizeof out);
	OK(sg_node_get_props(s, n, &out));
	assert_memory_equal(&out, &two, sizeof out);
	OK(sg_scene_quiesce(s));
	assert_int_equal(atomic_load(&b->refs), 1);
	assert_int_equal(sgi_props_interned(), base + 2);
	/* Set in an aborted transaction: the committed props stand, and the
	 * blocks it made go with it. */
	OK(sg_txn_begin(s));
	OK(sg_node_set_translate(s, n, t));
	OK(sg_node_set_props(s, n, &all));
	OK(sg_node_get_props(s, n, &out)); /* the writer reads its own */
	assert_memory_equal(&out, &all, sizeof out);
	OK(sg_node_set_props(s, n, &all2));
	OK(sg_txn_abort(s));
	OK(sg_node_get_props(s, n, &out));
	assert_memory_equal(&out, &two, sizeof out);
	assert_ptr_equal(ver_props(s, n), b);
	OK(sg_scene_quiesce(s));
	assert_int_equal(sgi_props_interned(), base + 2);
	/* The whole packing, committed with other edits; a clone shares it. */
	OK(sg_txn_begin(s));
	OK(sg_node_set_props(s, n, &all));
	OK(sg_node_set_translate(s, n, t));
	OK(sg_node_add_child(s, n, k));
	OK(sg_txn_commit(s));
	OK(sg_node_get_props(s, n, &out));
	assert_memory_equal(&out, &all, sizeof out);
	b = ver_props(s, n);
	OK(sg_node_set_mask(s, n, 3));
	assert_ptr_equal(ver_props(s, n), b);
	OK(sg_node_get_props(s, n, &out));
	assert_memory_equal(&out, &all, sizeof out);
	/* Cleared in an aborted transaction, then for good. */
	OK(sg_txn_begin(s));
	OK(sg_node_set_props(s, n, NULL));
	OK(sg_txn_abort(s));
	OK(sg_node_get_props(s, n, &out));
	assert_memory_equal(&out, &all, sizeof out);
	OK(sg_node_set_props(s, n, NULL));
	assert_null(ver_props(s, n));
	OK(sg_node_get_props(s, n, &out));
	assert_int_equal(out.set, 0);
	/* A refused call changes nothing. */
	all.opacity = 2;
	EXPECT(SG_EINVAL, sg_node_set_props(s, k, &all));
	OK(sg_node_get_props(s, k, &out));
	assert_memory_equal(&out, &edge, sizeof out);
	OK(sg_scene_quiesce(s));
	assert_int_equal(sgi_props_interned(), base + 1);
	OK(sg_node_destroy(s, k));
	OK(sg_node_destroy(s, n));
	OK(sg_scene_quiesce(s));
	assert_int_equal(sgi_props_interned(), base);
}

static sg_cb_result vpre(sg_node n, const sg_view_info *i, void *u) { (void)n, (void)i, (void)u; return SG_CB_CONTINUE; }
static sg_cb_result vpost(sg_node n, const sg_view_info *i, void *u) { (void)n, (void)i, (void)u; return SG_CB_PRUNE; }
static void rpre(sg_node n, void *u) { (void)n, (void)u; }
static void rpost(sg_node n, void *u) { (void)n, (void)u; }
static int swcb(sg_node n, const sg_view_info *i, void *u) { (void)n, (void)i, (void)u; return 0; }

static void test_callbacks(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	int u1, u2, u3;
	struct seen r;
	OK(sg_node_create(s, &n));
	OK(sg_node_set_view_callbacks(s, n, vpre, vpost, &u1));
	OK(sg_node_set_render_callbacks(s, n, rpre, rpost, &u2));
	OK(sg_node_set_switch_callback(s, n, swcb, &u3));
	r = peek(s, n);
	assert_true(r.view_pre == vpre && r.view_post == vpost && r.view_user == &u1);
	assert_true(r.render_pre == rpre && r.render_post == rpost && r.render_user == &u2);
	assert_true(r.switch_cb == swcb && r.switch_user == &u3);
	EXPECT(SG_ESTALE, sg_node_set_view_callbacks(s, SG_NULL_NODE, vpre, vpost, NULL));
	EXPECT(SG_ESTALE, sg_node_set_render_callbacks(s, SG_NULL_NODE, rpre, rpost, NULL));
	EXPECT(SG_ESTALE, sg_node_set_switch_callback(s, SG_NULL_NODE, swcb, NULL));
	EXPECT(SG_EINVAL, sg_node_set_view_callbacks(NULL, n, vpre, vpost, NULL));
	EXPECT(SG_EINVAL, sg_node_set_render_callbacks(NULL, n, rpre, rpost, NULL));
	EXPECT(SG_EINVAL, sg_node_set_switch_callback(NULL, n, swcb, NULL));
	OK(sg_node_set_view_callbacks(s, n, NULL, NULL, NULL));
	OK(sg_node_set_render_callbacks(s, n, NULL, NULL, NULL));
	OK(sg_node_set_switch_callback(s, n, NULL, NULL));
	r = peek(s, n);
	assert_true(!r.view_pre && !r.view_post && !r.view_user && !r.render_pre && !r.render_post &&
	            !r.render_user && !r.switch_cb && !r.switch_user);
	OK(sg_node_destroy(s, n));
}

/* Writer calls of this header inside a reader section: SG_ESTATE. */
static void test_params_in_reader_section(void **state)
{
	sg_scene *s = *state;
	sg_node n;
	sg_camera3d c = good_cam();
	sg_props p;
	memset(&p, 0, sizeof p);
	OK(sg_node_create(s, &n));
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_node_set_camera3d(s, n, &c));
	EXPECT(SG_ESTATE, sg_node_set_camera2d(s, n, NULL));
	EXPECT(SG_ESTATE, sg_node_set_light(s, n, 0, NULL));
	EXPECT(SG_ESTATE, sg_node_set_background(s, n, NULL));
	EXPECT(SG_ESTATE, sg_node_set_fog(s, n, NULL));
	EXPECT(SG_ESTATE, sg_node_set_clip_plane(s, n, 0, NULL));
	EXPECT(SG_ESTATE, sg_node_set_props(s, n, &p));
	EXPECT(SG_ESTATE, sg_node_set_view_callbacks(s, n, NULL, NULL, NULL));
	EXPECT(SG_ESTATE, sg_node_set_render_callbacks(s, n, NULL, NULL, NULL));
	EXPECT(SG_ESTATE, sg_node_set_switch_callback(s, n, NULL, NULL));
	OK(sg_node_get_props(s, n, &p));
	OK(sg_read_end(s));
	assert_int_equal(has(s, n), 0);
	OK(sg_node_destroy(s, n));
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, sgt_setup_scene, sgt_teardown_scene)
	const struct CMUnitTest tests[] = {
		T(test_camera3d), T(test_camera2d_background_fog), T(test_lights_clip), T(test_params_copy_on_write),
		T(test_props),    T(test_props_interned),              T(test_callbacks),
		T(test_params_in_reader_section),
	};
	return cmocka_run_group_tests_name("params", tests, NULL, NULL);
}
