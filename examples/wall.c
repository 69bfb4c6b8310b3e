/*
 * wall — a tiled display: 2x2 tiles (sg/wall.h), each a pipe in a thread of
 * its own drawing its part of one view, every tile from the same snapshot;
 * the wall's image is the four put together.
 *
 *   sg_wall MODEL OUT.png [COLS ROWS]
 */
#include <stdio.h>
#include <stdlib.h>

#include "sg/sg.h"

int main(int argc, char **argv)
{
	sg_camera3d cam = {.eye = {0, 0.3f, 1.6f}, .up = {0, 1, 0}, .fovy_deg = 45, .znear = 0.05f, .zfar = 100,
	                   .eye_sep = 0.05f, .focal = 1.6f};
	int cols = argc > 4 ? atoi(argv[3]) : 2, rows = argc > 4 ? atoi(argv[4]) : 2, i;
	sg_scene *s;
	sg_node root, spin, model;
	sg_wall_config cfg;
	sg_wall *w;
	sg_image img = {0};

	if ((argc != 3 && argc != 5) || cols < 1 || rows < 1 || cols > 8 || rows > 8) {
		fprintf(stderr, "usage: sg_wall MODEL OUT.png [COLS ROWS (1-8)]\n");
		return 2;
	}
	sg_scene_create(NULL, &s);
	if (sg_model_load(s, argv[1], NULL, &model, NULL) != SG_OK) {
		fprintf(stderr, "sg_wall: %s\n", sg_errmsg());
		return 1;
	}
	/* The model's own node centres and scales it; turn a node above it. */
	sg_node_create(s, &root);
	sg_node_create(s, &spin);
	sg_node_set_camera3d(s, root, &cam);
	sg_node_add_child(s, root, spin);
	sg_node_add_child(s, spin, model);
	/* Tiles of 320x240; every tile draws red-blue stereo. */
	sg_wall_config_default(&cfg, cols, rows, 320, 240);
	cfg.pipe.stereo = SG_STEREO_ANAGLYPH;
	if (sg_wall_create(s, &cfg, &w) != SG_OK) {
		fprintf(stderr, "sg_wall: %s\n", sg_errmsg());
		return 1;
	}
	for (i = 0; i < 3; i++) /* a few frames, turning the model */
		if (sg_node_set_rotate(s, spin, 0.4f * (float)i, (float[3]){0, 1, 0}) || sg_wall_frame(w, root)) {
			fprintf(stderr, "sg_wall: %s\n", sg_errmsg());
			return 1;
		}
	if (sg_wall_read_image(w, &img) || sg_image_write_png(&img, argv[2])) {
		fprintf(stderr, "sg_wall: %s\n", sg_errmsg());
		return 1;
	}
	printf("sg_wall: %dx%d tiles, %dx%d image %s (backend %s)\n", cols, rows, img.width, img.height, argv[2],
	       sg_backend_name());
	sg_image_free(&img);
	sg_wall_destroy(w);
	return sg_scene_destroy(s) != SG_OK;
}
