/*
 * sgview.h — the parts of sgview (tools/sgview), a viewer that writes images:
 * options (opts.c), the scene (world.c), writer threads (writers.c), the
 * display — pipes or a wall — (display.c), the stats line (stats.c), and
 * with --window the interactive loop (interact.c) showing the display's
 * images in an X11 window (window.c).
 */
#ifndef SGVIEW_H
#define SGVIEW_H

#include <pthread.h>
#include <stdatomic.h>

#include "scene_boxes.h"
#include "sg/sg.h"

/* Exit codes: 0 done; 1 a failure while running (rendering, writing a
 * file); 2 bad input (option, number, model file). */
enum { SGV_OK = 0, SGV_FAIL = 1, SGV_USAGE = 2 };

struct sgv_opts {
	const char *model;      /* NULL: the benchmark scene of `boxes` leaves */
	long boxes;
	int width, height;      /* the whole image */
	int pipes;              /* pipes each drawing the whole view (default 1) */
	int cols, rows;         /* --wall CxR: a wall of tiles instead (0: none) */
	sg_mode mode;
	sg_stereo stereo;
	sg_retained retained;
	long frames;
	double orbit_deg;       /* camera orbit over all frames */
	int writers;
	double rate;            /* each writer's transactions per second (0: flat out) */
	const char *out;        /* PNG file name pattern with one %d (frame), or NULL */
	int quiet;              /* no stats lines */
	int window;             /* --window: show the frames in an X11 window */
	int frames_set;         /* --frames given (a window otherwise runs until closed) */
	int orbit_set;          /* --orbit given (a window otherwise starts still) */
};

/* Parses argv; SGV_OK, or SGV_USAGE after a message (--help: prints the
 * help and sets *done). */
int sgv_parse(int argc, char **argv, struct sgv_opts *o, int *done);
/* Formats the --out pattern for frame i (suffix before ".png" for the
 * right eye of a pair, else ""); 0 on success. */
int sgv_out_name(const char *pattern, long frame, const char *suffix, char *buf, size_t cap);

/* The scene: its root, the camera's home and what writers move. */
struct sgv_world {
	sg_scene *s;
	sg_node root;
	sg_node spin;           /* model: the node writers rotate */
	struct boxes boxes;     /* benchmark scene (model == NULL) */
	int is_model;
	sg_camera3d home;       /* camera at frame 0 */
};

int sgv_world_build(struct sgv_world *w, const struct sgv_opts *o);
/* Puts the camera at its orbit position for frame i of n. */
sg_status sgv_world_orbit(struct sgv_world *w, const struct sgv_opts *o, long i);
/* Puts the camera at the home view turned by az_deg about the vertical axis
 * through the point looked at, raised by el_deg (clamped short of the
 * poles) and at zoom times the home distance. */
sg_status sgv_world_view(struct sgv_world *w, double az_deg, double el_deg, double zoom);
void sgv_world_free(struct sgv_world *w);

/* Writer threads: each commits transactions that move the scene. */
struct sgv_writers {
	int n;
	pthread_t *t;
	struct sgv_writer *w;
	atomic_int stop;
};
int sgv_writers_start(struct sgv_writers *ws, struct sgv_world *w, const struct sgv_opts *o);
/* Writer latency (begin to commit) since the last call, all writers:
 * p50 and max in microseconds, transactions and failures. */
void sgv_writers_take(struct sgv_writers *ws, double *p50_us, double *max_us, long *count, long *failed);
void sgv_writers_stop(struct sgv_writers *ws);

/* The display: N pipes drawing the whole view (pipe 0 in the caller's
 * thread, the others in their own threads, in step), or a wall. */
struct sgv_display;
int sgv_display_create(struct sgv_display **d, struct sgv_world *w, const struct sgv_opts *o);
sg_status sgv_display_frame(struct sgv_display *d);
/* Completes a frame still in flight (latency modes). */
sg_status sgv_display_flush(struct sgv_display *d);
/* The last image (eye 1: the right eye of a pair); free with sg_image_free. */
sg_status sgv_display_image(struct sgv_display *d, int eye, sg_image *out);
/* Last frame's view and render stage, ns (view: 0 when not known, a wall). */
void sgv_display_stages(struct sgv_display *d, double *view_ns, double *render_ns);
const char *sgv_display_describe(struct sgv_display *d, char *buf, size_t cap);
void sgv_display_destroy(struct sgv_display *d);

/* A second's frames, for the stats line. */
struct sgv_stats {
	double t0, last;        /* start, last line */
	long frames, total;
	double *ms;             /* frame times of this second */
	double view_ms, render_ms;
	long cap;
	long fails;             /* writer transactions that failed, all seconds */
};
void sgv_stats_init(struct sgv_stats *st);
void sgv_stats_frame(struct sgv_stats *st, double ms, double view_ns, double render_ns);
/* Prints a line once a second has passed (or when `force`: the rest). */
void sgv_stats_maybe_print(struct sgv_stats *st, struct sgv_writers *ws, int force, int quiet);
void sgv_stats_free(struct sgv_stats *st);

/* --window: renders into an X11 window until it is closed (or --frames
 * run out); mouse and keys steer it (interact.c's help).  *d may be
 * replaced (a new mode or stereo makes a new display).  Returns an exit
 * code; SGV_USAGE when this build or the machine has no X display. */
int sgv_interact(struct sgv_world *w, struct sgv_opts *o, struct sgv_display **d, struct sgv_writers *ws,
                 struct sgv_stats *st);
double sgv_now(void);

#endif
