/*
 * world.c — sgview's scene: a model file under a node the writers spin,
 * or the benchmark scene (bench/scene_boxes.c); and the camera's orbit.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sgview.h"

static int fail(const char *what)
{
	fprintf(stderr, "sgview: %s: %s\n", what, sg_errmsg());
	return SGV_FAIL;
}

static int build_model(struct sgv_world *w, const struct sgv_opts *o)
{
	sg_model_options mo;
	sg_model_info mi;
	sg_node model;
	sg_camera3d cam;
	float bg[4] = {0.1f, 0.1f, 0.15f, 1};
	sg_model_options_default(&mo);
	mo.size = 1; /* centred, largest extent 1: one camera fits every model */
	if (sg_model_load(w->s, o->model, &mo, &model, &mi) != SG_OK) {
		fprintf(stderr, "sgview: cannot load model '%s': %s\n", o->model, sg_errmsg());
		return SGV_USAGE;
	}
	memset(&cam, 0, sizeof cam);
	cam.eye[1] = 0.35f;
	cam.eye[2] = 1.8f;
	cam.up[1] = 1;
	cam.fovy_deg = 45;
	cam.znear = 0.05f;
	cam.zfar = 100;
	cam.eye_sep = 0.06f;
	cam.focal = 1.8f;
	if (sg_txn_begin(w->s) || sg_node_create(w->s, &w->root) || sg_node_create(w->s, &w->spin) ||
	    sg_node_add_child(w->s, w->root, w->spin) || sg_node_add_child(w->s, w->spin, model) ||
	    sg_node_set_camera3d(w->s, w->root, &cam) || sg_node_set_background(w->s, w->root, bg) ||
	    sg_txn_commit(w->s)) {
		sg_txn_abort(w->s);
		return fail("cannot build the scene");
	}
	w->home = cam;
	printf("sgview: model %s: %u meshes, %u vertices, %u triangles\n", o->model, mi.meshes, mi.vertices,
	       mi.triangles);
	return SGV_OK;
}

int sgv_world_build(struct sgv_world *w, const struct sgv_opts *o)
{
	memset(w, 0, sizeof *w);
	if (sg_scene_create(NULL, &w->s) != SG_OK)
		return fail("cannot create the scene");
	if (o->model) {
		w->is_model = 1;
		return build_model(w, o);
	}
	if (boxes_build(w->s, &w->boxes, o->boxes, o->width, o->height))
		return fail("cannot build the benchmark scene");
	w->root = w->boxes.root;
	if (sg_node_get_camera3d(w->s, w->root, &w->home) != SG_OK)
		return fail("no camera");
	printf("sgview: benchmark scene, %ld leaves (%ld visible)\n", w->boxes.n, w->boxes.visible);
	return SGV_OK;
}

sg_status sgv_world_orbit(struct sgv_world *w, const struct sgv_opts *o, long i)
{
	if (o->orbit_deg == 0)
		return SG_OK;
	return sgv_world_view(w, o->orbit_deg * (double)i / (double)o->frames, 0, 1);
}

sg_status sgv_world_view(struct sgv_world *w, double az_deg, double el_deg, double zoom)
{
	sg_camera3d c = w->home;
	const float *at = w->home.at;
	double v[3] = {w->home.eye[0] - at[0], w->home.eye[1] - at[1], w->home.eye[2] - at[2]};
	double r = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), h = hypot(v[0], v[2]);
	/* The home eye's own azimuth and elevation, then the user's on top. */
	double az = atan2(v[0], v[2]) + az_deg * M_PI / 180.0;
	double el = atan2(v[1], h) + el_deg * M_PI / 180.0;
	if (el > 1.5)
		el = 1.5;
	if (el < -1.5)
		el = -1.5;
	r *= zoom;
	c.eye[0] = at[0] + (float)(r * cos(el) * sin(az));
	c.eye[1] = at[1] + (float)(r * sin(el));
	c.eye[2] = at[2] + (float)(r * cos(el) * cos(az));
	return sg_node_set_camera3d(w->s, w->root, &c);
}

void sgv_world_free(struct sgv_world *w)
{
	if (!w->is_model)
		boxes_free(&w->boxes);
	sg_scene_destroy(w->s);
	w->s = NULL;
}
