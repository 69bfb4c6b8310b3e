/*
 * sgt_render.h — the renderer tests' add-on to sgt.h (header-only): the
 * same asserts, clock and status names, plus scene builders, one group
 * set-up for the test program's scene, and image checks.
 *
 *   scene, sgt_group_setup/teardown   the program's one scene, made and
 *                                     destroyed around the group;
 *   sgt_box_prim, sgt_quad_prim,      builders (a prim, a translated node,
 *   sgt_node_at, sgt_diffuse,         a material, a camera);
 *   sgt_camera
 *   sgt_render, sgt_px, sgt_golden    one frame, a pixel, a golden image.
 */
#ifndef SGT_RENDER_H
#define SGT_RENDER_H

#include "sgt.h"

/* The scene a render test program draws: made by sgt_group_setup. */
static sg_scene *scene __attribute__((unused));

static inline int sgt_group_setup(void **st)
{
	(void)st;
	return sg_scene_create(NULL, &scene) == SG_OK ? 0 : -1;
}

static inline int sgt_group_teardown(void **st)
{
	(void)st;
	return sg_scene_destroy(scene) == SG_OK ? 0 : -1;
}

/* A unit box, 12 triangles with flat normals; colours if rgba != NULL. */
static inline sg_prim sgt_box_prim(sg_scene *s, const float *rgba)
{
	static const float P[8][3] = {{-.5f, -.5f, -.5f}, {.5f, -.5f, -.5f}, {.5f, .5f, -.5f}, {-.5f, .5f, -.5f},
	                              {-.5f, -.5f, .5f},  {.5f, -.5f, .5f},  {.5f, .5f, .5f},  {-.5f, .5f, .5f}};
	static const int F[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
	static const float N[6][3] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};
	static const int T[6] = {0, 1, 2, 0, 2, 3};
	float pos[108], nrm[108], col[144];
	int f, i, c, k = 0;
	sg_prim p;
	for (f = 0; f < 6; f++)
		for (i = 0; i < 6; i++, k++)
			for (c = 0; c < 3; c++) {
				pos[k * 3 + c] = P[F[f][T[i]]][c];
				nrm[k * 3 + c] = N[f][c];
			}
	for (k = 0; k < 36; k++)
		for (c = 0; c < 4; c++)
			col[k * 4 + c] = rgba ? rgba[c] : 1;
	OK(sg_prim_create(s, SG_TRIANGLES, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 36, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, p, SG_ATTR_NORMAL, nrm, 36, SG_COPY, NULL, NULL));
	if (rgba)
		OK(sg_prim_set_array(s, p, SG_ATTR_COLOR, col, 36, SG_COPY, NULL, NULL));
	return p;
}

/* A quad in the z = 0 plane, [-h,h]^2, facing +z, with texture coordinates. */
static inline sg_prim sgt_quad_prim(sg_scene *s, float h)
{
	float pos[12] = {-h, -h, 0, h, -h, 0, h, h, 0, -h, h, 0};
	float nrm[12] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
	float tex[8] = {0, 0, 1, 0, 1, 1, 0, 1};
	sg_prim p;
	OK(sg_prim_create(s, SG_QUADS, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 4, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, p, SG_ATTR_NORMAL, nrm, 4, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, p, SG_ATTR_TEXCOORD, tex, 4, SG_COPY, NULL, NULL));
	return p;
}

static inline sg_node sgt_node_at(sg_scene *s, sg_node parent, float x, float y, float z)
{
	sg_node n;
	float t[3] = {x, y, z};
	OK(sg_node_create(s, &n));
	OK(sg_node_set_translate(s, n, t));
	if (parent.id)
		OK(sg_node_add_child(s, parent, n));
	return n;
}

static inline void sgt_diffuse(sg_scene *s, sg_node n, float r, float g, float b, float opacity)
{
	sg_props pr;
	memset(&pr, 0, sizeof pr);
	pr.set = SG_PROP_DIFFUSE | (opacity < 1 ? SG_PROP_OPACITY : 0);
	pr.diffuse[0] = r;
	pr.diffuse[1] = g;
	pr.diffuse[2] = b;
	pr.diffuse[3] = 1;
	pr.opacity = opacity;
	OK(sg_node_set_props(s, n, &pr));
}

static inline void sgt_camera(sg_scene *s, sg_node n, float ex, float ey, float ez)
{
	sg_camera3d c;
	memset(&c, 0, sizeof c);
	c.eye[0] = ex;
	c.eye[1] = ey;
	c.eye[2] = ez;
	c.up[1] = 1;
	c.fovy_deg = 45;
	c.znear = 0.1f;
	c.zfar = 1000;
	c.eye_sep = 0.3f;
	c.focal = ez;
	OK(sg_node_set_camera3d(s, n, &c));
}

static inline const unsigned char *sgt_px(const sg_image *im, int x, int y)
{
	return im->rgba + 4 * ((size_t)y * im->width + x);
}

static inline sg_image sgt_render(sg_scene *s, sg_node root, const sg_pipe_config *cfg)
{
	sg_pipe *p;
	sg_image im = {0};
	OK(sg_pipe_create(s, cfg, &p));
	OK(sg_pipe_frame(p, root));
	OK(sg_pipe_flush(p));
	OK(sg_pipe_read_image(p, 0, &im));
	OK(sg_pipe_destroy(p));
	return im;
}

/*
 * Compares with a golden PNG in tests/golden (SG_GOLDEN_DIR).  With
 * SG_UPDATE_GOLDEN=1 in the environment it writes the golden instead.
 * Tolerance, stated once for every golden test: a pixel differs when a
 * channel is off by more than 2; at most 0.2% of pixels may differ.
 * (llvmpipe is bit-identical across runs and thread counts on one CPU; the
 * allowance covers other CPU feature sets, see shared notes on OSMesa.)
 */
static inline void sgt_golden(const sg_image *im, const char *name)
{
	char path[512];
	sg_image g = {0};
	long nd = 0;
	int md = 0;
	snprintf(path, sizeof path, "%s/%s.png", SG_GOLDEN_DIR, name);
	if (getenv("SG_UPDATE_GOLDEN")) {
		OK(sg_image_write_png(im, path));
		return;
	}
	if (sg_image_read_png(&g, path) != SG_OK)
		fail_msg("golden %s missing: run with SG_UPDATE_GOLDEN=1 to make it", path);
	OK(sg_image_compare(im, &g, 2, &nd, &md));
	if (getenv("SG_GOLDEN_DIFF_DIR")) {
		char out[512];
		snprintf(out, sizeof out, "%s/%s.png", getenv("SG_GOLDEN_DIFF_DIR"), name);
		sg_image_write_png(im, out);
	}
	sg_image_free(&g);
	if (nd > (long)im->width * im->height / 500)
		fail_msg("%s: %ld pixels differ from the golden (max channel diff %d)", name, nd, md);
}

#endif
