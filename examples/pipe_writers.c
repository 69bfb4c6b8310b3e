/*
 * pipe_writers — a pipe renders while writer threads change the scene.
 *
 *   sg_pipe_writers MODEL OUT.png [WRITERS]
 *
 * Three copies of MODEL side by side, each under a node that one writer
 * thread owns: every transaction turns its node and lifts it, two edits
 * that a frame shows together or not at all.  The main thread renders
 * frames meanwhile (the pipe is its own: a pipe belongs to the thread that
 * made it) and, once the writers are done, saves the last one.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>

#include "sg/sg.h"

#define MAXW 8
#define TXNS 200

static sg_scene *S;
static sg_node spin[MAXW];
static atomic_int running;

static void *writer(void *arg)
{
	long id = (long)arg, k;
	static const float up[3] = {0, 1, 0};
	for (k = 0; k < TXNS; k++) {
		float t[3] = {(float)id - 1, 0.1f * (float)(k % 5), 0};
		/* Both edits become visible at once, at the commit. */
		if (sg_txn_begin(S) || sg_node_set_rotate(S, spin[id], 0.05f * (float)k, up) ||
		    sg_node_set_translate(S, spin[id], t) || sg_txn_commit(S)) {
			fprintf(stderr, "writer %ld: %s\n", id, sg_errmsg());
			sg_txn_abort(S);
			break;
		}
	}
	atomic_fetch_sub(&running, 1);
	return NULL;
}

int main(int argc, char **argv)
{
	sg_camera3d cam = {.eye = {0, 0.8f, 3.2f}, .up = {0, 1, 0}, .fovy_deg = 45, .znear = 0.05f, .zfar = 100};
	sg_model_options mo;
	sg_node root, model;
	sg_pipe_config cfg;
	sg_pipe *p;
	sg_image img = {0};
	pthread_t t[MAXW];
	long i, n = argc > 3 ? atol(argv[3]) : 3, frames = 0;

	if (argc < 3 || argc > 4 || n < 1 || n > MAXW) {
		fprintf(stderr, "usage: sg_pipe_writers MODEL OUT.png [WRITERS 1-%d]\n", MAXW);
		return 2;
	}
	sg_scene_create(NULL, &S);
	sg_model_options_default(&mo);
	mo.size = 0.8f;
	if (sg_model_load(S, argv[1], &mo, &model, NULL) != SG_OK) {
		fprintf(stderr, "sg_pipe_writers: %s\n", sg_errmsg());
		return 1;
	}
	/* The scene in one transaction; the model is shared by every copy. */
	sg_txn_begin(S);
	sg_node_create(S, &root);
	sg_node_set_camera3d(S, root, &cam);
	for (i = 0; i < n; i++) {
		sg_node_create(S, &spin[i]);
		sg_node_add_child(S, spin[i], model);
		sg_node_add_child(S, root, spin[i]);
	}
	if (sg_txn_commit(S) != SG_OK) {
		fprintf(stderr, "sg_pipe_writers: %s\n", sg_errmsg());
		return 1;
	}
	sg_pipe_config_default(&cfg, 640, 360);
	if (sg_pipe_create(S, &cfg, &p) != SG_OK) {
		fprintf(stderr, "sg_pipe_writers: %s\n", sg_errmsg());
		return 1;
	}
	atomic_store(&running, (int)n);
	for (i = 0; i < n; i++)
		pthread_create(&t[i], NULL, writer, (void *)i);
	do { /* at least one frame after the last commit */
		if (sg_pipe_frame(p, root) != SG_OK)
			break;
		frames++;
	} while (atomic_load(&running) > 0 || frames < 2);
	for (i = 0; i < n; i++)
		pthread_join(t[i], NULL);
	if (sg_pipe_frame(p, root) || sg_pipe_read_image(p, 0, &img) || sg_image_write_png(&img, argv[2])) {
		fprintf(stderr, "sg_pipe_writers: %s\n", sg_errmsg());
		return 1;
	}
	printf("sg_pipe_writers: %ld writers x %d transactions while %ld frames rendered; %s (backend %s)\n", n,
	       TXNS, frames + 1, argv[2], sg_backend_name());
	sg_image_free(&img);
	sg_pipe_destroy(p);
	return sg_scene_destroy(S) != SG_OK;
}
