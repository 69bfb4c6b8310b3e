/* hello_model — the smallest sg program: load a model, draw it, save a PNG.
 *   sg_hello_model MODEL OUT.png      (MODEL: any file Assimp reads) */
#include <stdio.h>

#include "sg/sg.h"

int main(int argc, char **argv)
{
	sg_scene *s;
	sg_node root, model;
	sg_pipe *p;
	sg_pipe_config cfg;
	sg_image img = {0};
	sg_camera3d cam = {.eye = {0, 0.3f, 1.8f}, .up = {0, 1, 0}, .fovy_deg = 45, .znear = 0.05f, .zfar = 100};

	if (argc != 3) {
		fprintf(stderr, "usage: sg_hello_model MODEL OUT.png\n");
		return 2;
	}
	sg_scene_create(NULL, &s);
	/* Loaded centred, its largest extent 1 (sg/model.h defaults). */
	if (sg_model_load(s, argv[1], NULL, &model, NULL) != SG_OK) {
		fprintf(stderr, "sg_hello_model: %s\n", sg_errmsg());
		return 1;
	}
	sg_node_create(s, &root);
	sg_node_set_camera3d(s, root, &cam);
	sg_node_add_child(s, root, model);
	sg_pipe_config_default(&cfg, 640, 480);
	if (sg_pipe_create(s, &cfg, &p) || sg_pipe_frame(p, root) || sg_pipe_read_image(p, 0, &img) ||
	    sg_image_write_png(&img, argv[2])) {
		fprintf(stderr, "sg_hello_model: %s\n", sg_errmsg());
		return 1;
	}
	printf("sg_hello_model: %s -> %s (backend %s)\n", argv[1], argv[2], sg_backend_name());
	sg_image_free(&img);
	sg_pipe_destroy(p);
	return sg_scene_destroy(s);
}
