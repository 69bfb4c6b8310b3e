/*
 * scene_boxes.h — the benchmark scene of the renderer issue, built with the
 * public API: the same leaves, grid, colours and camera as floor.c (read
 * its header comment), under a balanced hierarchy of fan-out 8, so that
 * the hidden half is culled near the root.
 */
#ifndef SCENE_BOXES_H
#define SCENE_BOXES_H

#include "sg/sg.h"

struct boxes {
	sg_node root, camera;
	sg_node top;           /* the hierarchy's top group, below root */
	sg_prim box;           /* shared by every leaf, as the floor's one list */
	long n, visible, side;
	double d, cx, cy;      /* eye at (cx, cy, d) */
	sg_node *leaf;         /* n leaves */
	float (*home)[3];      /* each leaf's translation */
};

/* Builds the scene under a new root; 0 on success. */
int boxes_build(sg_scene *s, struct boxes *b, long n, int width, int height);
void boxes_free(struct boxes *b);

#endif
