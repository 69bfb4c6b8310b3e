/*
 * test_render.c — what a pipe draws: golden images and checks computed
 * from the scene (lit shapes, texture, transparency order, LOD, 2D overlay,
 * red-blue stereo, a 2x2 wall against one pipe, every processing mode and
 * both retained paths drawing the same image, properties carried packed or
 * merged drawing the same image, the view stage's plain leaf and the node
 * that is one but for a child, runs of plain leaves drawing what the same
 * leaves draw as nodes).
 */
#include <dlfcn.h>

#include "sgt_render.h"

#define W 320
#define H 240


static sg_node lit_scene(void)
{
	sg_node root, n;
	sg_prim box;
	float axis[3] = {1, 1, 0};
	int i;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 6);
	box = sgt_box_prim(scene, NULL);
	for (i = 0; i < 3; i++) {
		n = sgt_node_at(scene, root, (float)(i - 1) * 1.6f, 0, 0);
		OK(sg_node_set_rotate(scene, n, 0.6f, axis));
		sgt_diffuse(scene, n, i == 0, i == 1, i == 2, 1);
		OK(sg_node_add_prim(scene, n, box));
	}
	return root;
}

static void cfg_init(sg_pipe_config *c, sg_mode mode)
{
	sg_pipe_config_default(c, W, H);
	c->mode = mode;
}

static void test_lit_golden(void **st)
{
	sg_pipe_config c;
	sg_image im;
	const unsigned char *px;
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	im = sgt_render(scene, lit_scene(), &c);
	/* The left box is red, the middle green, the right blue. */
	px = sgt_px(&im, 160 - 82, 120);
	assert_true(px[0] > 100 && px[1] < 40 && px[2] < 40);
	px = sgt_px(&im, 160, 120);
	assert_true(px[1] > 100 && px[0] < 40 && px[2] < 40);
	px = sgt_px(&im, 160 + 82, 120);
	assert_true(px[2] > 100 && px[0] < 40 && px[1] < 40);
	/* Background in the corner. */
	px = sgt_px(&im, 2, 2);
	assert_true(px[0] == 0 && px[1] == 0 && px[2] == 0 && px[3] == 255);
	sgt_golden(&im, "lit");
	sg_image_free(&im);
}

/* Every processing mode, with either retained path, draws root as ref. */
static void expect_every_mode(const sg_image *ref, sg_node root)
{
	sg_pipe_config c;
	sg_image im;
	long nd;
	int m, r, md;
	for (m = 0; m < SG_MODE_COUNT; m++)
		for (r = 0; r < 2; r++) {
			cfg_init(&c, (sg_mode)m);
			c.retained = r ? SG_RETAINED_BUFFERS : SG_RETAINED_DISPLAY_LISTS;
			im = sgt_render(scene, root, &c);
			OK(sg_image_compare(ref, &im, 0, &nd, &md));
			if (nd)
				fail_msg("mode %d retained %d: %ld pixels differ (by up to %d)", m, r, nd, md);
			sg_image_free(&im);
		}
}

/* The view stage draws a translated node over one primitive as a plain
 * leaf, without a level of its own, and keeps the last leaf's primitive
 * for the frame: a node that is such a leaf but for a child must draw the
 * child too, once it gets one, and leaves over different primitives each
 * draw their own. */
static void test_leaf_and_not_quite(void **st)
{
	sg_node root, a, b, c;
	sg_pipe_config cf;
	sg_image im;
	const unsigned char *px;
	(void)st;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 6);
	a = sgt_node_at(scene, root, -1.6f, 0, 0);
	sgt_diffuse(scene, a, 1, 0, 0, 1);
	OK(sg_node_add_prim(scene, a, sgt_box_prim(scene, NULL)));
	c = sgt_node_at(scene, root, 0, 0, 0);
	sgt_diffuse(scene, c, 0, 0, 1, 1);
	OK(sg_node_add_prim(scene, c, sgt_box_prim(scene, NULL)));
	cfg_init(&cf, SG_MODE_MULTISTAGE);
	im = sgt_render(scene, root, &cf);
	px = sgt_px(&im, 160 + 82, 120);
	assert_true(px[0] == 0 && px[1] == 0 && px[2] == 0); /* nothing on the right yet */
	sg_image_free(&im);
	/* a, drawn as a plain leaf so far, gets a child on the right. */
	b = sgt_node_at(scene, a, 3.2f, 0, 0);
	sgt_diffuse(scene, b, 0, 1, 0, 1);
	OK(sg_node_add_prim(scene, b, sgt_box_prim(scene, NULL)));
	im = sgt_render(scene, root, &cf);
	px = sgt_px(&im, 160 - 82, 120);
	assert_true(px[0] > 100 && px[1] < 40 && px[2] < 40);
	px = sgt_px(&im, 160, 120);
	assert_true(px[2] > 100 && px[0] < 40 && px[1] < 40);
	px = sgt_px(&im, 160 + 82, 120);
	if (!(px[1] > 100 && px[0] < 40 && px[2] < 40))
		fail_msg("the child of a translated one-primitive node: got %d %d %d, want green", px[0], px[1], px[2]);
	expect_every_mode(&im, root);
	sg_image_free(&im);
}

/*
 * Runs of plain leaves, each one list entry after what changed of its
 * base matrix, primitive and props (dlist.h), draw what the same leaves
 * draw through visit(), where an empty child makes each a node of its own:
 * leaves with their own props, without, under a group's props and not,
 * under a scaling group, over alternating primitives, one textured, one
 * with vertex colours.
 */
static sg_node leaf_runs_scene(int general, sg_prim box, sg_prim tinted, sg_prim quad)
{
	static const float sc[3] = {0.9f, 0.8f, 1.0f};
	sg_props gp;
	sg_node root, grp[2], leaf, empty;
	int g, i;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 9);
	grp[0] = sgt_node_at(scene, root, 0, 1.2f, 0);
	OK(sg_node_set_scale(scene, grp[0], sc));
	grp[1] = sgt_node_at(scene, root, 0, -1.2f, 0);
	memset(&gp, 0, sizeof gp);
	gp.set = SG_PROP_DIFFUSE | SG_PROP_EMISSION;
	gp.diffuse[0] = 0.3f, gp.diffuse[1] = 0.4f, gp.diffuse[2] = 0.9f, gp.diffuse[3] = 1;
	gp.emission[0] = 0.2f, gp.emission[3] = 1;
	OK(sg_node_set_props(scene, grp[1], &gp));
	for (g = 0; g < 2; g++)
		for (i = 0; i < 8; i++) {
			sg_prim pr = i == 5 ? quad : i % 2 ? tinted : box;
			leaf = sgt_node_at(scene, grp[g], (float)i - 3.5f, 0.3f * (float)(i % 3), -0.2f * (float)i);
			if (i % 3 == 0)
				sgt_diffuse(scene, leaf, 0.9f, 0.2f + 0.1f * (float)i, 0.1f, 1);
			else if (i % 3 == 2)
				sgt_diffuse(scene, leaf, 0.1f, 0.9f, 0.1f * (float)i, 1);
			OK(sg_node_add_prim(scene, leaf, pr));
			if (general) {
				OK(sg_node_create(scene, &empty));
				OK(sg_node_add_child(scene, leaf, empty));
			}
		}
	return root;
}

static void test_leaf_runs_draw_as_nodes(void **st)
{
	static const float tint[4] = {0.9f, 0.6f, 0.2f, 1};
	unsigned char tex[4 * 4 * 4];
	sg_texture t;
	sg_prim box, tinted, quad;
	sg_pipe_config c;
	sg_image ref, im;
	long nd, lit = 0;
	int md, x, y;
	(void)st;
	for (x = 0; x < 16; x++) {
		tex[4 * x] = (unsigned char)(x * 16);
		tex[4 * x + 1] = 255;
		tex[4 * x + 2] = (unsigned char)(255 - x * 16);
		tex[4 * x + 3] = 255;
	}
	box = sgt_box_prim(scene, NULL);
	tinted = sgt_box_prim(scene, tint);
	quad = sgt_quad_prim(scene, 0.45f);
	OK(sg_texture_create(scene, 4, 4, tex, SG_COPY, NULL, NULL, &t));
	OK(sg_prim_set_texture(scene, quad, t));
	cfg_init(&c, SG_MODE_MULTISTAGE);
	ref = sgt_render(scene, leaf_runs_scene(1, box, tinted, quad), &c);
	for (y = 0; y < H; y++)
		for (x = 0; x < W; x++)
			lit += sgt_px(&ref, x, y)[0] + sgt_px(&ref, x, y)[1] + sgt_px(&ref, x, y)[2] > 0;
	if (lit < W * H / 20)
		fail_msg("the scene drew only %ld pixels", lit);
	im = sgt_render(scene, leaf_runs_scene(0, box, tinted, quad), &c);
	OK(sg_image_compare(&ref, &im, 0, &nd, &md));
	if (nd)
		fail_msg("leaves as list entries: %ld pixels differ from the same leaves as nodes (by up to %d)", nd, md);
	sg_image_free(&im);
	expect_every_mode(&ref, leaf_runs_scene(0, box, tinted, quad));
	sg_image_free(&ref);
}

/*
 * A primitive with vertex colours drives the material's ambient and
 * diffuse through GL_COLOR_MATERIAL; the next leaf with the same props,
 * without vertex colours, draws with its props' ambient, not the last
 * vertex colour: the same as when it is drawn alone.
 */
static sg_node ambient_scene(int after_tinted, sg_prim box, sg_prim tinted)
{
	sg_props pr;
	sg_node root, a, b;
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_AMBIENT | SG_PROP_DIFFUSE;
	pr.ambient[0] = pr.ambient[1] = pr.ambient[2] = pr.ambient[3] = 1;
	pr.diffuse[0] = 0.2f, pr.diffuse[1] = 0.2f, pr.diffuse[2] = 0.2f, pr.diffuse[3] = 1;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 9);
	if (after_tinted) {
		a = sgt_node_at(scene, root, -1.6f, 0, 0);
		OK(sg_node_set_props(scene, a, &pr));
		OK(sg_node_add_prim(scene, a, tinted));
	}
	b = sgt_node_at(scene, root, 1.6f, 0, 0);
	OK(sg_node_set_props(scene, b, &pr));
	OK(sg_node_add_prim(scene, b, box));
	return root;
}

static void test_vertex_colours_leave_no_material(void **st)
{
	static const float tint[4] = {0.9f, 0.1f, 0.1f, 1};
	sg_prim box = sgt_box_prim(scene, NULL), tinted = sgt_box_prim(scene, tint);
	sg_pipe_config c;
	sg_image alone, after;
	long lit = 0;
	int x, y;
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	alone = sgt_render(scene, ambient_scene(0, box, tinted), &c);
	after = sgt_render(scene, ambient_scene(1, box, tinted), &c);
	for (y = 0; y < H; y++)
		for (x = W / 2; x < W; x++) {
			const unsigned char *a = sgt_px(&alone, x, y), *b = sgt_px(&after, x, y);
			lit += a[0] > 0;
			if (memcmp(a, b, 3))
				fail_msg("at (%d, %d) the box after a vertex-coloured one drew %d %d %d, alone %d %d %d",
				         x, y, b[0], b[1], b[2], a[0], a[1], a[2]);
		}
	if (lit < 100)
		fail_msg("the box drew only %ld pixels", lit);
	sg_image_free(&alone);
	sg_image_free(&after);
}

/*
 * A render callback may load its own modelview: the plain leaves after it
 * under the same matrix still draw where they are (the executor loads
 * their base once per run and must not trust it across a callback).  The
 * callback finds glLoadIdentity through the platform the library links.
 */
static void (*load_identity)(void);
static void cb_load_identity(sg_node n, void *user)
{
	(void)n;
	if (user)
		load_identity();
}

static sg_node callback_scene(int mess, sg_prim box)
{
	sg_node root, g, leaf;
	int i;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 9);
	for (i = 0; i < 2; i++) {
		leaf = sgt_node_at(scene, root, -2.4f + 1.2f * (float)i, 0, 0);
		OK(sg_node_add_prim(scene, leaf, box));
	}
	OK(sg_node_create(scene, &g)); /* no transform: its leaves share the base */
	OK(sg_node_add_child(scene, root, g));
	OK(sg_node_set_render_callbacks(scene, g, cb_load_identity, NULL, mess ? &load_identity : NULL));
	for (i = 2; i < 5; i++) {
		leaf = sgt_node_at(scene, g, -2.4f + 1.2f * (float)i, 0.5f * (float)(i % 2), 0);
		OK(sg_node_add_prim(scene, leaf, box));
	}
	return root;
}

static void test_callback_between_leaves(void **st)
{
	typedef void *(*getproc_t)(const char *);
	getproc_t gp;
	sg_prim box = sgt_box_prim(scene, NULL);
	sg_pipe_config c;
	sg_pipe *p;
	sg_image ref, im;
	long nd;
	int md, osmesa;
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	OK(sg_pipe_create(scene, &c, &p)); /* the platform the pipes below get */
	osmesa = sg_pipe_platform(p) == SG_PLATFORM_OSMESA;
	sg_pipe_destroy(p);
	gp = (getproc_t)dlsym(RTLD_DEFAULT, osmesa ? "OSMesaGetProcAddress" : "eglGetProcAddress");
	assert_non_null(gp);
	assert_non_null(load_identity = (void (*)(void))gp("glLoadIdentity"));
	ref = sgt_render(scene, callback_scene(0, box), &c);
	im = sgt_render(scene, callback_scene(1, box), &c);
	OK(sg_image_compare(&ref, &im, 0, &nd, &md));
	if (nd)
		fail_msg("after a callback that loads the identity, %ld pixels differ (by up to %d)", nd, md);
	sg_image_free(&im);
	expect_every_mode(&ref, callback_scene(1, box));
	sg_image_free(&ref);
}

/*
 * A render callback may leave any GL state behind (sg/params.h): here
 * colour material on with a red current colour, lighting, texturing and
 * renormalizing off, textures replacing the colour, the identity
 * modelview and the texture matrix mode.  What the
 * stage sets per draw it sets again after a callback: a node drawn on its
 * own matrix (the quad, under the same matrix as the one before it), and
 * the plain leaves after it, draw as they do without the callback.
 */
typedef void (*gl_cap_t)(unsigned);
static gl_cap_t gl_enable, gl_disable, gl_matrix_mode;
static void (*gl_color4f)(float, float, float, float);
static void (*gl_tex_envi)(unsigned, unsigned, int);
static void cb_mess(sg_node n, void *user)
{
	(void)n;
	if (!user)
		return;
	gl_enable(0x0B57); /* GL_COLOR_MATERIAL */
	gl_color4f(1, 0, 0, 1);
	gl_disable(0x0B50); /* GL_LIGHTING */
	gl_disable(0x0DE1); /* GL_TEXTURE_2D */
	gl_disable(0x0BA1); /* GL_NORMALIZE */
	gl_tex_envi(0x2300, 0x2200, 0x1E01); /* GL_TEXTURE_ENV_MODE: GL_REPLACE */
	load_identity();
	gl_matrix_mode(0x1702); /* GL_TEXTURE */
}

static sg_node mess_scene(int mess, sg_prim box, sg_texture t)
{
	static const float two[3] = {2, 2, 2}; /* the quads' normals need renormalizing */
	sg_node root, y, e, c, leaf;
	sg_prim q0 = sgt_quad_prim(scene, 0.25f), q1 = sgt_quad_prim(scene, 0.4f);
	int i;
	OK(sg_prim_set_texture(scene, q0, t));
	OK(sg_prim_set_texture(scene, q1, t));
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 9);
	leaf = sgt_node_at(scene, root, -3, -2.5f, 0);
	OK(sg_node_add_prim(scene, leaf, box));
	/* y draws on its own matrix (a child makes it no plain leaf), then c,
	 * which has no transform, on the same one. */
	y = sgt_node_at(scene, root, 0, -1, 0);
	OK(sg_node_set_scale(scene, y, two));
	OK(sg_node_add_prim(scene, y, q0));
	OK(sg_node_create(scene, &e));
	OK(sg_node_add_child(scene, y, e));
	OK(sg_node_create(scene, &c));
	OK(sg_node_add_child(scene, y, c));
	OK(sg_node_set_render_callbacks(scene, c, cb_mess, NULL, mess ? &load_identity : NULL));
	OK(sg_node_add_prim(scene, c, q1));
	for (i = 0; i < 3; i++) {
		leaf = sgt_node_at(scene, c, -1.2f + 1.2f * (float)i, 1, 0);
		OK(sg_node_add_prim(scene, leaf, box));
	}
	return root;
}

static void test_callback_leaves_gl_state(void **st)
{
	typedef void *(*getproc_t)(const char *);
	unsigned char tex[4 * 4 * 4];
	getproc_t gp;
	sg_prim box = sgt_box_prim(scene, NULL);
	sg_texture t;
	sg_pipe_config c;
	sg_pipe *p;
	sg_image ref, im;
	long nd;
	int i, md, osmesa;
	(void)st;
	for (i = 0; i < 16; i++) {
		tex[4 * i] = 255;
		tex[4 * i + 1] = tex[4 * i + 2] = (unsigned char)((i + i / 4) % 2 ? 255 : 0);
		tex[4 * i + 3] = 255;
	}
	OK(sg_texture_create(scene, 4, 4, tex, SG_COPY, NULL, NULL, &t));
	cfg_init(&c, SG_MODE_MULTISTAGE);
	OK(sg_pipe_create(scene, &c, &p));
	osmesa = sg_pipe_platform(p) == SG_PLATFORM_OSMESA;
	sg_pipe_destroy(p);
	gp = (getproc_t)dlsym(RTLD_DEFAULT, osmesa ? "OSMesaGetProcAddress" : "eglGetProcAddress");
	assert_non_null(gp);
	assert_non_null(load_identity = (void (*)(void))gp("glLoadIdentity"));
	assert_non_null(gl_enable = (gl_cap_t)gp("glEnable"));
	assert_non_null(gl_disable = (gl_cap_t)gp("glDisable"));
	assert_non_null(gl_matrix_mode = (gl_cap_t)gp("glMatrixMode"));
	assert_non_null(gl_color4f = (void (*)(float, float, float, float))gp("glColor4f"));
	assert_non_null(gl_tex_envi = (void (*)(unsigned, unsigned, int))gp("glTexEnvi"));
	ref = sgt_render(scene, mess_scene(0, box, t), &c);
	im = sgt_render(scene, mess_scene(1, box, t), &c);
	OK(sg_image_compare(&ref, &im, 0, &nd, &md));
	if (nd)
		fail_msg("after a callback that leaves GL state behind, %ld pixels differ (by up to %d)", nd, md);
	sg_image_free(&im);
	expect_every_mode(&ref, mess_scene(1, box, t));
	sg_image_free(&ref);
}

static void test_modes_and_retained_agree(void **st)
{
	sg_pipe_config c;
	sg_image ref;
	sg_node root = lit_scene();
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	ref = sgt_render(scene, root, &c);
	expect_every_mode(&ref, root);
	sg_image_free(&ref);
}

/* out = base with over's set fields over it: the merge the view stage
 * does, written out field by field as the API documents it. */
static void props_over(sg_props *out, const sg_props *base, const sg_props *over)
{
	*out = *base;
	out->set |= over->set;
	if (over->set & SG_PROP_AMBIENT)
		memcpy(out->ambient, over->ambient, sizeof out->ambient);
	if (over->set & SG_PROP_DIFFUSE)
		memcpy(out->diffuse, over->diffuse, sizeof out->diffuse);
	if (over->set & SG_PROP_SPECULAR)
		memcpy(out->specular, over->specular, sizeof out->specular);
	if (over->set & SG_PROP_EMISSION)
		memcpy(out->emission, over->emission, sizeof out->emission);
	if (over->set & SG_PROP_SHININESS)
		out->shininess = over->shininess;
	if (over->set & SG_PROP_OPACITY)
		out->opacity = over->opacity;
	if (over->set & SG_PROP_LINE_WIDTH)
		out->line_width = over->line_width;
	if (over->set & SG_PROP_POINT_SIZE)
		out->point_size = over->point_size;
	if (over->set & SG_PROP_SHADING)
		out->shading = over->shading;
	if (over->set & SG_PROP_LIGHTING)
		out->lighting = over->lighting;
}

/*
 * A group's properties over its leaves' own, however the view stage
 * carries them (a node's fields packed into the list, or merged there
 * first when a child or a transparent draw needs the whole), draw what
 * each leaf's fully merged properties, set on the leaf alone, draw: in
 * every mode.  A third scene without properties shows that they matter.
 */
static sg_node props_scene(int merged, int none)
{
	static const sg_props dflt = {SG_PROP_ALL, {0.2f, 0.2f, 0.2f, 1}, {0.8f, 0.8f, 0.8f, 1}, {0, 0, 0, 1},
	                              {0, 0, 0, 1}, 0, 1, 1, 1, SG_SHADE_SMOOTH, 1};
	sg_props g = {SG_PROP_ALL, {0.3f, 0.1f, 0.1f, 1}, {0.9f, 0.2f, 0.1f, 1}, {0.5f, 0.5f, 0.5f, 1},
	              {0.05f, 0.0f, 0.1f, 1}, 20, 1, 2, 3, SG_SHADE_FLAT, 1};
	sg_props own[3] = {{0}, {SG_PROP_DIFFUSE | SG_PROP_SPECULAR, .diffuse = {0.1f, 0.9f, 0.2f, 1},
	                         .specular = {0.9f, 0.9f, 0.2f, 1}},
	                   {SG_PROP_EMISSION | SG_PROP_OPACITY, .emission = {0.1f, 0.1f, 0.6f, 1}, .opacity = 0.6f}};
	float axis[3] = {0, 1, 1};
	sg_node root, grp, leaf;
	sg_prim box = sgt_box_prim(scene, NULL);
	int i;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 6);
	grp = sgt_node_at(scene, root, 0, 0, 0);
	if (!merged && !none)
		OK(sg_node_set_props(scene, grp, &g));
	/* The first leaf sets nothing (it draws the group's packed props), the
	 * second sets its own over the group's, the third is turned (visit()
	 * rather than the leaf path) and transparent. */
	for (i = 0; i < 3; i++) {
		sg_props m, gm;
		leaf = sgt_node_at(scene, grp, (float)(i - 1) * 1.6f, 0.2f * (float)i, 0);
		if (i == 2)
			OK(sg_node_set_rotate(scene, leaf, 0.5f, axis));
		props_over(&gm, &dflt, &g);
		props_over(&m, &gm, &own[i]);
		if (none)
			;
		else if (merged)
			OK(sg_node_set_props(scene, leaf, &m));
		else if (own[i].set)
			OK(sg_node_set_props(scene, leaf, &own[i]));
		OK(sg_node_add_prim(scene, leaf, box));
	}
	return root;
}

static void test_props_carried_as_merged(void **st)
{
	sg_pipe_config c;
	sg_image ref, bare;
	sg_node packed = props_scene(0, 0), merged = props_scene(1, 0), none = props_scene(0, 1);
	long nd;
	int md;
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	ref = sgt_render(scene, merged, &c);
	bare = sgt_render(scene, none, &c);
	OK(sg_image_compare(&ref, &bare, 0, &nd, &md));
	if (nd < 1000)
		fail_msg("properties changed only %ld pixels", nd);
	expect_every_mode(&ref, packed);
	sg_image_free(&bare);
	sg_image_free(&ref);
}

static void test_texture(void **st)
{
	enum { T = 8 };
	unsigned char tex[T * T * 4];
	sg_node root, n;
	sg_prim q;
	sg_texture t;
	sg_texture_params tp = {SG_FILTER_NEAREST, SG_FILTER_NEAREST, SG_WRAP_CLAMP, SG_WRAP_CLAMP, 0};
	sg_props pr;
	sg_pipe_config c;
	sg_image im;
	int x, y, red = 0, white = 0;
	(void)st;
	for (y = 0; y < T; y++)
		for (x = 0; x < T; x++) {
			unsigned char *p = tex + 4 * (y * T + x);
			int odd = (x + y) & 1;
			p[0] = 255;
			p[1] = p[2] = odd ? 255 : 0;
			p[3] = 255;
		}
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 2.5f);
	n = sgt_node_at(scene, root, 0, 0, 0);
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_LIGHTING | SG_PROP_DIFFUSE;
	pr.lighting = 0;
	pr.diffuse[0] = pr.diffuse[1] = pr.diffuse[2] = pr.diffuse[3] = 1;
	OK(sg_node_set_props(scene, n, &pr));
	q = sgt_quad_prim(scene, 1);
	OK(sg_texture_create(scene, T, T, tex, SG_COPY, NULL, NULL, &t));
	OK(sg_texture_set_params(scene, t, &tp));
	OK(sg_prim_set_texture(scene, q, t));
	OK(sg_node_add_prim(scene, n, q));
	cfg_init(&c, SG_MODE_MULTISTAGE);
	im = sgt_render(scene, root, &c);
	for (y = 40; y < 200; y++)
		for (x = 80; x < 240; x++) {
			const unsigned char *p = sgt_px(&im, x, y);
			red += p[0] > 200 && p[1] < 30 && p[2] < 30;
			white += p[0] > 200 && p[1] > 200 && p[2] > 200;
		}
	/* A checkerboard: about as much red as white, and nothing else. */
	assert_true(red > 10000 && white > 10000);
	assert_true(red + white > 160 * 160 * 95 / 100);
	assert_true(abs(red - white) < (red + white) / 10);
	sgt_golden(&im, "textured");
	sg_image_free(&im);
}

static void test_transparency_back_to_front(void **st)
{
	sg_node root, near_, far_;
	sg_prim q = sgt_quad_prim(scene, 3);
	sg_props pr;
	sg_pipe_config c;
	sg_image im;
	const unsigned char *px;
	(void)st;
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 5);
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_LIGHTING;
	pr.lighting = 0;
	OK(sg_node_set_props(scene, root, &pr));
	/* Graph order near first: only sorting draws the far one first. */
	near_ = sgt_node_at(scene, root, 0, 0, 1);
	far_ = sgt_node_at(scene, root, 0, 0, 0);
	sgt_diffuse(scene, near_, 0, 0, 1, 0.5f);
	sgt_diffuse(scene, far_, 1, 0, 0, 0.5f);
	OK(sg_node_add_prim(scene, near_, q));
	OK(sg_node_add_prim(scene, far_, q));
	cfg_init(&c, SG_MODE_MULTISTAGE);
	im = sgt_render(scene, root, &c);
	/* red over black = (0.5,0,0); blue over that = (0.25,0,0.5). */
	px = sgt_px(&im, W / 2, H / 2);
	if (!(px[0] >= 56 && px[0] <= 72 && px[2] >= 120 && px[2] <= 136 && px[1] < 8))
		fail_msg("blend order wrong: got %d %d %d, want about 64 0 128", px[0], px[1], px[2]);
	assert_int_equal(px[3], 255);
	sgt_golden(&im, "transparent");
	sg_image_free(&im);
}

static void lod_scene(sg_node *root, sg_node *cam)
{
	sg_node lod, fine, coarse;
	float t[2] = {5, 20};
	OK(sg_node_create(scene, root));
	*cam = *root;
	OK(sg_node_create(scene, &lod));
	OK(sg_node_add_child(scene, *root, lod));
	fine = sgt_node_at(scene, lod, 0, 0, 0);
	coarse = sgt_node_at(scene, lod, 0, 0, 0);
	sgt_diffuse(scene, fine, 1, 0, 0, 1);
	sgt_diffuse(scene, coarse, 0, 1, 0, 1);
	OK(sg_node_add_prim(scene, fine, sgt_box_prim(scene, NULL)));
	OK(sg_node_add_prim(scene, coarse, sgt_box_prim(scene, NULL)));
	OK(sg_node_set_lod(scene, lod, SG_LOD_DISTANCE, t, 2));
}

static void test_lod_by_distance(void **st)
{
	sg_node root, cam;
	sg_pipe_config c;
	sg_pipe *p;
	sg_image im = {0};
	const float dist[3] = {4, 10, 30};
	int i;
	(void)st;
	lod_scene(&root, &cam);
	cfg_init(&c, SG_MODE_MULTISTAGE);
	OK(sg_pipe_create(scene, &c, &p));
	for (i = 0; i < 3; i++) {
		const unsigned char *px;
		sgt_camera(scene, cam, 0, 0.3f, dist[i]);
		OK(sg_pipe_frame(p, root));
		OK(sg_pipe_read_image(p, 0, &im));
		px = sgt_px(&im, W / 2, H / 2);
		if (i == 0)
			assert_true(px[0] > 80 && px[1] < 20); /* near: the fine (red) child */
		else if (i == 1)
			assert_true(px[1] > 80 && px[0] < 20); /* middle: the coarse (green) one */
		else
			assert_true(px[0] == 0 && px[1] == 0 && px[2] == 0); /* beyond: nothing */
		sg_image_free(&im);
	}
	OK(sg_pipe_destroy(p));
}

/* sg_pipe_read_image keeps an image of the pipe's size (a copy per frame,
 * not an allocation), replaces one of another size, and leaves it alone
 * before the first frame. */
static void test_read_image_reuses(void **st)
{
	sg_node root = lit_scene();
	sg_pipe_config c;
	sg_pipe *p;
	sg_image im = {0}, fresh = {0}, first = {0};
	const unsigned char *kept;
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	OK(sg_pipe_create(scene, &c, &p));
	OK(sg_image_alloc(&im, 3, 3));
	kept = im.rgba;
	EXPECT(SG_ENOENT, sg_pipe_read_image(p, 0, &im));
	assert_true(im.rgba == kept && im.width == 3 && im.height == 3);
	OK(sg_pipe_frame(p, root));
	OK(sg_pipe_read_image(p, 0, &im)); /* another size: replaced */
	assert_int_equal(im.width, W);
	assert_int_equal(im.height, H);
	OK(sg_pipe_read_image(p, 0, &first));
	assert_memory_equal(im.rgba, first.rgba, (size_t)W * H * 4);
	kept = im.rgba;
	sgt_camera(scene, root, 0, 0, 12);
	OK(sg_pipe_frame(p, root));
	OK(sg_pipe_read_image(p, 0, &im)); /* the pipe's size: kept */
	assert_true(im.rgba == kept);
	OK(sg_pipe_read_image(p, 0, &fresh));
	assert_memory_equal(im.rgba, fresh.rgba, (size_t)W * H * 4);
	assert_memory_not_equal(im.rgba, first.rgba, (size_t)W * H * 4);
	sg_image_free(&im);
	sg_image_free(&fresh);
	sg_image_free(&first);
	OK(sg_pipe_destroy(p));
}

static void test_overlay_2d(void **st)
{
	sg_node root, ov;
	sg_pipe_config c;
	sg_image im;
	sg_props pr;
	sg_prim q;
	const unsigned char *px;
	(void)st;
	root = lit_scene();
	ov = sgt_node_at(scene, root, 0.5f, 0.5f, 0);
	OK(sg_node_set_mask(scene, ov, SG_PASS_2D | SG_CHANNEL_BOTH));
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_LIGHTING | SG_PROP_DIFFUSE;
	pr.diffuse[0] = pr.diffuse[1] = pr.diffuse[3] = 1;
	OK(sg_node_set_props(scene, ov, &pr));
	q = sgt_quad_prim(scene, 0.03f); /* [0.47, 0.53]^2 of the unit square */
	OK(sg_node_add_prim(scene, ov, q));
	cfg_init(&c, SG_MODE_MULTISTAGE);
	im = sgt_render(scene, root, &c);
	px = sgt_px(&im, W / 2, H / 2); /* over the green box: yellow wins */
	assert_true(px[0] > 240 && px[1] > 240 && px[2] < 10);
	px = sgt_px(&im, W / 2, H / 2 + 15); /* below the square: green box */
	assert_true(px[1] > 80 && px[0] < 40);
	sg_image_free(&im);
}

/* White boxes behind and in front of the zero-parallax plane (z = 0). */
static sg_node stereo_scene(void)
{
	sg_node root, n;
	sg_prim box = sgt_box_prim(scene, NULL);
	float axis[3] = {0, 1, 0};
	OK(sg_node_create(scene, &root));
	sgt_camera(scene, root, 0, 0, 6);
	n = sgt_node_at(scene, root, -1.2f, 0, -3);
	OK(sg_node_set_rotate(scene, n, 0.5f, axis));
	OK(sg_node_add_prim(scene, n, box));
	n = sgt_node_at(scene, root, 1.0f, 0, 2);
	OK(sg_node_set_rotate(scene, n, -0.5f, axis));
	OK(sg_node_add_prim(scene, n, box));
	return root;
}

static void test_stereo(void **st)
{
	sg_node root = stereo_scene();
	sg_pipe_config c;
	sg_pipe *p;
	sg_image ana, left = {0}, right = {0};
	long diff = 0;
	size_t i;
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	c.stereo = SG_STEREO_ANAGLYPH;
	ana = sgt_render(scene, root, &c);
	c.stereo = SG_STEREO_PAIR;
	OK(sg_pipe_create(scene, &c, &p));
	OK(sg_pipe_frame(p, root));
	OK(sg_pipe_read_image(p, 0, &left));
	OK(sg_pipe_read_image(p, 1, &right));
	OK(sg_pipe_destroy(p));
	/* The anaglyph is the left eye in red and the right eye in blue-green. */
	for (i = 0; i < (size_t)W * H; i++) {
		const unsigned char *a = ana.rgba + 4 * i, *l = left.rgba + 4 * i, *r = right.rgba + 4 * i;
		if (abs(a[0] - l[0]) > 1 || abs(a[1] - r[1]) > 1 || abs(a[2] - r[2]) > 1)
			fail_msg("anaglyph pixel %zu: %d %d %d vs left %d right %d %d", i, a[0], a[1], a[2], l[0], r[1], r[2]);
		diff += memcmp(l, r, 3) != 0;
	}
	assert_true(diff > 1000); /* the eyes see different images */
	sgt_golden(&ana, "anaglyph");
	sg_image_free(&ana);
	sg_image_free(&left);
	sg_image_free(&right);
}

static void test_wall_2x2_equals_one_pipe(void **st)
{
	sg_node root = lit_scene();
	sg_pipe_config c;
	sg_image whole, wall, tile;
	long nd;
	int md, tx, ty;
	(void)st;
	cfg_init(&c, SG_MODE_MULTISTAGE);
	whole = sgt_render(scene, root, &c);
	OK(sg_image_alloc(&wall, W, H));
	for (ty = 0; ty < 2; ty++)
		for (tx = 0; tx < 2; tx++) {
			sg_pipe_config_default(&c, W / 2, H / 2);
			c.display_width = W;
			c.display_height = H;
			c.tile_x = tx * W / 2;
			c.tile_y = ty * H / 2;
			tile = sgt_render(scene, root, &c);
			OK(sg_image_blit(&wall, c.tile_x, c.tile_y, &tile));
			sg_image_free(&tile);
		}
	/* Sub-frusta rasterize the same triangles; allow float noise on a few
	 * edge pixels (channel diff > 2 on at most 0.2% of pixels). */
	OK(sg_image_compare(&whole, &wall, 2, &nd, &md));
	if (nd > W * H / 500)
		fail_msg("wall differs from one pipe in %ld pixels (max %d)", nd, md);
	sg_image_free(&whole);
	sg_image_free(&wall);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lit_golden),
		cmocka_unit_test(test_modes_and_retained_agree),
		cmocka_unit_test(test_leaf_and_not_quite),
		cmocka_unit_test(test_leaf_runs_draw_as_nodes),
		cmocka_unit_test(test_vertex_colours_leave_no_material),
		cmocka_unit_test(test_callback_between_leaves),
		cmocka_unit_test(test_callback_leaves_gl_state),
		cmocka_unit_test(test_props_carried_as_merged),
		cmocka_unit_test(test_texture),
		cmocka_unit_test(test_transparency_back_to_front),
		cmocka_unit_test(test_lod_by_distance),
		cmocka_unit_test(test_read_image_reuses),
		cmocka_unit_test(test_overlay_2d),
		cmocka_unit_test(test_stereo),
		cmocka_unit_test(test_wall_2x2_equals_one_pipe),
	};
	return cmocka_run_group_tests(tests, sgt_group_setup, sgt_group_teardown);
}
