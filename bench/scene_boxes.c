/*
 * scene_boxes.c — see scene_boxes.h.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_boxes.h"

#define SPACING 1.5

/* floor.c's box: faces +X -X +Y -Y +Z -Z, counter-clockwise from outside. */
static void box_arrays(float pos[108], float nrm[108])
{
	static const int face[6][3][3] = {
		{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
		{{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
		{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
	};
	static const int corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
	static const int tri[6] = {0, 1, 2, 0, 2, 3};
	int f, k, a, v = 0;
	for (f = 0; f < 6; f++)
		for (k = 0; k < 6; k++, v++) {
			const int *c = corner[tri[k]];
			for (a = 0; a < 3; a++) {
				nrm[3 * v + a] = (float)face[f][0][a];
				pos[3 * v + a] = 0.5f * (float)(face[f][0][a] + c[0] * face[f][1][a] + c[1] * face[f][2][a]);
			}
		}
}

#define TRY(x)                                                                        \
	do {                                                                          \
		sg_status st_ = (x);                                                  \
		if (st_ != SG_OK) {                                                   \
			fprintf(stderr, "scene: %s: %s\n", #x, sg_errmsg());          \
			return -1;                                                    \
		}                                                                     \
	} while (0)

int boxes_build(sg_scene *s, struct boxes *b, long n, int width, int height)
{
	float pos[108], nrm[108];
	double aspect = (double)width / height, tan_half = tan(22.5 * M_PI / 180.0), half;
	sg_node *level;
	long i, cnt;
	sg_camera3d cam;
	memset(b, 0, sizeof *b);
	b->n = n;
	b->visible = n - n / 2;
	b->side = 1;
	while (b->side * b->side < b->visible)
		b->side++;
	b->cx = b->cy = 0.75 * (double)(b->side - 1);
	half = 0.75 * (double)(b->side - 1) + 0.5;
	b->d = 0.5 + half / (tan_half * (aspect < 1 ? aspect : 1));
	b->leaf = calloc((size_t)n, sizeof *b->leaf);
	b->home = calloc((size_t)n, sizeof *b->home);
	level = calloc((size_t)n, sizeof *level);
	if (!b->leaf || !b->home || !level) {
		free(level);
		return -1;
	}
	box_arrays(pos, nrm);
	TRY(sg_prim_create(s, SG_TRIANGLES, &b->box));
	TRY(sg_prim_set_array(s, b->box, SG_ATTR_POSITION, pos, 36, SG_COPY, NULL, NULL));
	TRY(sg_prim_set_array(s, b->box, SG_ATTR_NORMAL, nrm, 36, SG_COPY, NULL, NULL));
	for (i = 0; i < n; i++) {
		long k = i < b->visible ? i : i - b->visible;
		if (i % 1024 == 0) /* batches: one commit per 1024 leaves */
			TRY(sg_txn_begin(s));
		float *t = b->home[i];
		sg_props pr;
		int64_t j = i;
		t[0] = (float)(SPACING * (double)(k % b->side));
		t[1] = (float)(SPACING * (double)(k / b->side));
		t[2] = i < b->visible ? 0.0f : (float)(2 * b->d);
		memset(&pr, 0, sizeof pr);
		pr.set = SG_PROP_AMBIENT | SG_PROP_DIFFUSE;
		pr.diffuse[0] = pr.ambient[0] = (float)(64 + (97 * j) % 192) / 255.0f;
		pr.diffuse[1] = pr.ambient[1] = (float)(64 + (57 * j + 64) % 192) / 255.0f;
		pr.diffuse[2] = pr.ambient[2] = (float)(64 + (23 * j + 128) % 192) / 255.0f;
		pr.diffuse[3] = pr.ambient[3] = 1;
		TRY(sg_node_create(s, &b->leaf[i]));
		TRY(sg_node_set_translate(s, b->leaf[i], t));
		TRY(sg_node_set_props(s, b->leaf[i], &pr));
		TRY(sg_node_add_prim(s, b->leaf[i], b->box));
		level[i] = b->leaf[i];
		if (i % 1024 == 1023 || i == n - 1)
			TRY(sg_txn_commit(s));
	}
	/* Balanced fan-out 8, bottom-up; leaves stay in index order, so the
	 * visible and hidden halves meet in as few groups as possible. */
	for (cnt = n; cnt > 1;) {
		long g = 0;
		TRY(sg_txn_begin(s));
		for (i = 0; i < cnt; i += 8, g++) {
			sg_node grp;
			long j;
			TRY(sg_node_create(s, &grp));
			for (j = i; j < i + 8 && j < cnt; j++)
				TRY(sg_node_add_child(s, grp, level[j]));
			level[g] = grp;
		}
		TRY(sg_txn_commit(s));
		cnt = g;
	}
	TRY(sg_node_create(s, &b->root));
	b->camera = b->root;
	if (n) {
		TRY(sg_node_add_child(s, b->root, level[0]));
		b->top = level[0];
	}
	free(level);
	memset(&cam, 0, sizeof cam);
	cam.eye[0] = cam.at[0] = (float)b->cx;
	cam.eye[1] = cam.at[1] = (float)b->cy;
	cam.eye[2] = (float)b->d;
	cam.up[1] = 1;
	cam.fovy_deg = 45;
	cam.znear = 0.1f;
	/* The floor's far plane (floor.c), unless it would clip the grid: from
	 * about 600k leaves on, d passes 1000 and a far plane at 1000 culled
	 * every leaf, so that the scale series' 1M point drew nothing. */
	cam.zfar = b->d + 1 > 1000 ? (float)(2 * b->d) : 1000;
	cam.eye_sep = 0.5f;
	cam.focal = (float)(0.8 * b->d); /* the grid lies behind the zero-parallax plane */
	TRY(sg_node_set_camera3d(s, b->root, &cam));
	{
		float bg[4] = {0.1f, 0.1f, 0.15f, 1};
		TRY(sg_node_set_background(s, b->root, bg));
	}
	return 0;
}

void boxes_free(struct boxes *b)
{
	free(b->leaf);
	free(b->home);
	memset(b, 0, sizeof *b);
}
