/*
 * consumer.c — a program of a user's own, built against an installed sg
 * (tests/consumer/run.sh): renders one box on one pipe and checks that the
 * centre pixel is not the clear colour, and that the library it linked is
 * the backend it asked for.
 *
 *   consumer BACKEND    exit 0 when both hold, 1 otherwise
 */
#include <stdio.h>
#include <string.h>

#include <sg/sg.h>

#define W 64
#define H 48

#define CHECK(call)                                                                                \
	do {                                                                                       \
		sg_status st_ = (call);                                                            \
		if (st_ != SG_OK) {                                                                \
			fprintf(stderr, "consumer: %s: %s (%s)\n", #call, sg_strerror(st_), sg_errmsg()); \
			return 1;                                                                  \
		}                                                                                  \
	} while (0)

int main(int argc, char **argv)
{
	static const float pos[] = {-.5f, -.5f, 0, .5f, -.5f, 0, .5f, .5f, 0, -.5f, .5f, 0};
	static const float nrm[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
	sg_scene *s;
	sg_node root;
	sg_prim quad;
	sg_camera3d cam;
	sg_pipe_config cfg;
	sg_pipe *p;
	sg_image im = {0};
	const unsigned char *px;
	int ok;

	if (argc != 2) {
		fprintf(stderr, "usage: consumer BACKEND\n");
		return 2;
	}
	if (strcmp(sg_backend_name(), argv[1]) != 0) {
		fprintf(stderr, "consumer: linked backend '%s', wanted '%s'\n", sg_backend_name(), argv[1]);
		return 1;
	}
	CHECK(sg_scene_create(NULL, &s));
	CHECK(sg_node_create(s, &root));
	memset(&cam, 0, sizeof cam);
	cam.eye[2] = 3;
	cam.up[1] = 1;
	cam.fovy_deg = 45;
	cam.znear = 0.1f;
	cam.zfar = 100;
	CHECK(sg_node_set_camera3d(s, root, &cam));
	CHECK(sg_prim_create(s, SG_QUADS, &quad));
	CHECK(sg_prim_set_array(s, quad, SG_ATTR_POSITION, pos, 4, SG_COPY, NULL, NULL));
	CHECK(sg_prim_set_array(s, quad, SG_ATTR_NORMAL, nrm, 4, SG_COPY, NULL, NULL));
	CHECK(sg_node_add_prim(s, root, quad));

	sg_pipe_config_default(&cfg, W, H);
	cfg.clear[0] = cfg.clear[1] = cfg.clear[2] = 0;
	cfg.clear[3] = 1;
	CHECK(sg_pipe_create(s, &cfg, &p));
	CHECK(sg_pipe_frame(p, root));
	CHECK(sg_pipe_flush(p));
	CHECK(sg_pipe_read_image(p, 0, &im));
	px = im.rgba + 4 * ((size_t)(H / 2) * W + W / 2);
	ok = px[0] > 16 || px[1] > 16 || px[2] > 16;
	printf("consumer: backend %s, centre pixel %u %u %u %u: %s\n", sg_backend_name(), px[0], px[1], px[2],
	       px[3], ok ? "drawn" : "the clear colour");
	sg_image_free(&im);
	CHECK(sg_pipe_destroy(p));
	CHECK(sg_scene_destroy(s));
	return ok ? 0 : 1;
}
