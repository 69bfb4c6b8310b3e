/*
 * sgview — looks at a scene: renders a model file (or the benchmark
 * scene) with the library's options, writes PNG frames, and prints a stats
 * line a second.  sgview --help lists the options and exit codes.
 */
#include <stdio.h>
#include <stdlib.h>

#include "sgview.h"

/* Writes frame i's image (both eyes of a pair); 0 on success. */
static int write_frame(struct sgv_display *d, const struct sgv_opts *o, long i)
{
	char path[4096];
	int eye;
	for (eye = 0; eye < (o->stereo == SG_STEREO_PAIR ? 2 : 1); eye++) {
		sg_image img = {0};
		sg_status st = sgv_display_image(d, eye, &img);
		if (st == SG_ENOENT)
			return 0; /* latency modes: no image yet after the first frame */
		if (st || sgv_out_name(o->out, i, eye ? "-right" : "", path, sizeof path) ||
		    sg_image_write_png(&img, path)) {
			fprintf(stderr, "sgview: cannot write frame %ld to '%s': %s\n", i, o->out, sg_errmsg());
			sg_image_free(&img);
			return -1;
		}
		sg_image_free(&img);
	}
	return 0;
}

int main(int argc, char **argv)
{
	struct sgv_opts o;
	struct sgv_world w;
	struct sgv_writers ws;
	struct sgv_display *d = NULL;
	struct sgv_stats st;
	char desc[256];
	int rc, done;
	long i;

	if ((rc = sgv_parse(argc, argv, &o, &done)) || done)
		return rc;
	printf("sgview: backend %s\n", sg_backend_name());
	if ((rc = sgv_world_build(&w, &o))) {
		sgv_world_free(&w);
		return rc;
	}
	if ((rc = sgv_display_create(&d, &w, &o))) {
		sgv_display_destroy(d);
		sgv_world_free(&w);
		return rc;
	}
	printf("sgview: %s, %ld frames, orbit %.0f deg, %d writer%s\n", sgv_display_describe(d, desc, sizeof desc),
	       o.frames, o.orbit_deg, o.writers, o.writers == 1 ? "" : "s");
	if (sgv_writers_start(&ws, &w, &o)) {
		fprintf(stderr, "sgview: cannot start the writers\n");
		rc = SGV_FAIL;
	}
	sgv_stats_init(&st);
	if (o.window && !rc) {
		rc = sgv_interact(&w, &o, &d, &ws, &st);
		o.frames = 0; /* the window's loop drew them */
	}
	for (i = 0; i < o.frames && !rc; i++) {
		double t0 = sgv_now(), vns, rns;
		sg_status s;
		if ((s = sgv_world_orbit(&w, &o, i)) || (s = sgv_display_frame(d))) {
			fprintf(stderr, "sgview: frame %ld: %s: %s\n", i, sg_strerror(s), sg_errmsg());
			rc = SGV_FAIL;
			break;
		}
		sgv_display_stages(d, &vns, &rns);
		sgv_stats_frame(&st, (sgv_now() - t0) * 1e3, vns, rns);
		/* With one frame of latency, the image after call i is frame i-1's;
		 * the last frame's is written after the flush. */
		if (o.out && write_frame(d, &o, o.mode >= SG_MODE_MULTISTAGE_PARALLEL ? i - 1 : i))
			rc = SGV_FAIL;
		sgv_stats_maybe_print(&st, &ws, 0, o.quiet);
	}
	/* A pipe completes its last frame on a flush; a wall's tiles keep theirs
	 * (sg/wall.h), so a wall in those modes writes frames 0 .. N-2. */
	if (!rc && !o.window && o.mode >= SG_MODE_MULTISTAGE_PARALLEL && !o.cols) {
		if (sgv_display_flush(d) != SG_OK || (o.out && write_frame(d, &o, o.frames - 1)))
			rc = SGV_FAIL;
	}
	sgv_stats_maybe_print(&st, &ws, 1, o.quiet);
	sgv_writers_stop(&ws);
	if (!rc && st.fails) {
		fprintf(stderr, "sgview: %ld writer transactions failed\n", st.fails);
		rc = SGV_FAIL;
	}
	sgv_stats_free(&st);
	sgv_display_destroy(d);
	sgv_world_free(&w);
	return rc;
}
