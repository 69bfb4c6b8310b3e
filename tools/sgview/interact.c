/*
 * interact.c — sgview --window: the frame loop with a window on it.
 *
 * Each turn takes the window's pending input, applies it (camera, mode,
 * stereo, overlay), renders one frame and shows the display's image with
 * the stats overlay.  A new processing mode or stereo mode needs new pipes
 * (both are fixed when a pipe is created), so the display is flushed,
 * destroyed and made again with the new options; the scene and the writers
 * carry on.  Every change is also printed on stdout, which is what the
 * suite's scripted run (tests/test_sgview_window.sh) reads beside its
 * screenshots.
 */
#include <stdio.h>
#include <string.h>

#include "sgview.h"

#ifdef SGV_HAVE_X11
#include "window.h"

static const char *const mode_name[] = {"serial", "multistage", "parallel", "viewparallel"};
static const char *const stereo_name[] = {"mono", "anaglyph", "pair"};

struct view {
	double az, el, zoom;
	int dirty;
};

/* Makes the display again after o's mode or stereo changed. */
static int remake(struct sgv_display **d, struct sgv_world *w, struct sgv_opts *o)
{
	char desc[256];
	sgv_display_destroy(*d);
	*d = NULL;
	if (sgv_display_create(d, w, o) != SGV_OK)
		return SGV_FAIL;
	printf("sgview: now %s\n", sgv_display_describe(*d, desc, sizeof desc));
	return SGV_OK;
}

/* Applies one key; returns 1 to quit, -1 on failure, else 0. */
static int key(int k, struct view *v, int *overlay, struct sgv_display **d, struct sgv_world *w,
               struct sgv_opts *o)
{
	switch (k) {
	case 'q':
	case SGV_KEY_ESCAPE:
		return 1;
	case 'm':
		o->mode = (sg_mode)((o->mode + 1) % SG_MODE_COUNT);
		printf("sgview: key m: mode %s\n", mode_name[o->mode]);
		return remake(d, w, o) ? -1 : 0;
	case 's':
		/* A window shows one image: mono and anaglyph (pair is for files). */
		o->stereo = o->stereo == SG_STEREO_ANAGLYPH ? SG_STEREO_MONO : SG_STEREO_ANAGLYPH;
		printf("sgview: key s: stereo %s\n", stereo_name[o->stereo]);
		return remake(d, w, o) ? -1 : 0;
	case 'o':
		*overlay = !*overlay;
		printf("sgview: key o: overlay %s\n", *overlay ? "on" : "off");
		return 0;
	case 'r':
		v->az = v->el = 0;
		v->zoom = 1;
		v->dirty = 1;
		printf("sgview: key r: home view\n");
		return 0;
	default:
		return 0;
	}
}

int sgv_interact(struct sgv_world *w, struct sgv_opts *o, struct sgv_display **d, struct sgv_writers *ws,
                 struct sgv_stats *st)
{
	struct view v = {0, 0, 1, 0};
	int overlay = 1, rc = SGV_OK, quit = 0;
	double fps = 0, last_ms = 0, t_last = sgv_now();
	long i;
	sgv_window *win;

	if (o->stereo == SG_STEREO_PAIR) {
		fprintf(stderr, "sgview: --window shows mono or anaglyph, not --stereo pair\n");
		return SGV_USAGE;
	}
	win = sgv_window_open(o->width, o->height, "sgview");
	if (!win)
		return SGV_USAGE;
	printf("sgview: window %dx%d open\n", o->width, o->height);
	fflush(stdout);
	for (i = 0; i < o->frames && !quit && rc == SGV_OK; i++) {
		sgv_event ev;
		double t0, vns, rns;
		sg_status s;
		while ((ev = sgv_window_poll(win)).kind != SGV_EV_NONE && !quit) {
			int r = 0;
			if (ev.kind == SGV_EV_KEY)
				r = key(ev.key, &v, &overlay, d, w, o);
			else if (ev.kind == SGV_EV_CLOSE)
				r = 1;
			else if (ev.kind == SGV_EV_DRAG) {
				v.az -= ev.dx * 0.5;
				v.el += ev.dy * 0.5;
				v.dirty = 1;
			} else if (ev.kind == SGV_EV_ZOOM) {
				v.zoom *= ev.dz > 0 ? 0.9 : 1 / 0.9;
				v.dirty = 1;
			}
			if (r < 0)
				rc = SGV_FAIL;
			if (r)
				quit = 1;
		}
		if (quit)
			break;
		t0 = sgv_now();
		s = v.dirty || o->orbit_deg != 0
		            ? sgv_world_view(w, v.az + o->orbit_deg * (double)i / (double)o->frames, v.el, v.zoom)
		            : SG_OK;
		if (v.dirty) {
			printf("sgview: view azimuth %.0f elevation %.0f zoom %.2f\n", v.az, v.el, v.zoom);
			v.dirty = 0;
		}
		if (s || (s = sgv_display_frame(*d))) {
			fprintf(stderr, "sgview: frame %ld: %s: %s\n", i, sg_strerror(s), sg_errmsg());
			rc = SGV_FAIL;
			break;
		}
		last_ms = (sgv_now() - t0) * 1e3;
		sgv_display_stages(*d, &vns, &rns);
		sgv_stats_frame(st, last_ms, vns, rns);
		fps = 0.9 * fps + 0.1 * (1.0 / (sgv_now() - t_last + 1e-9));
		t_last = sgv_now();

		sg_image img = {0};
		if (sgv_display_image(*d, 0, &img) == SG_OK) {
			char text[512];
			snprintf(text, sizeof text,
			         "sgview  %s  %s  %s\n%.1f fps  frame %.1f ms  view %.2f ms  render %.2f ms\n"
			         "m mode  s stereo  o overlay  r home  q quit",
			         sg_backend_name(), mode_name[o->mode], stereo_name[o->stereo], fps, last_ms,
			         vns * 1e-6, rns * 1e-6);
			sgv_window_show(win, &img, overlay ? text : NULL);
			sg_image_free(&img);
		}
		sgv_stats_maybe_print(st, ws, 0, o->quiet);
		fflush(stdout);
	}
	printf("sgview: window closed after %ld frames\n", i);
	sgv_window_close(win);
	return rc;
}

#else

int sgv_interact(struct sgv_world *w, struct sgv_opts *o, struct sgv_display **d, struct sgv_writers *ws,
                 struct sgv_stats *st)
{
	fprintf(stderr, "sgview: built without X11 (libx11-dev): no --window\n");
	return SGV_USAGE;
}

#endif
