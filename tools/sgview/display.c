/*
 * display.c — where sgview's frames are drawn: N pipes each drawing the
 * whole view (pipe 0 in the caller's thread, the others each in a thread
 * of its own, since a pipe belongs to the thread that made it; all in step,
 * one frame each per call), or a wall of tiles (sg/wall.h).  A window
 * would be a third kind.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sgview.h"

struct helper {
	struct sgv_display *d;
	int idx;
	pthread_t t;
	sg_pipe *p;
	sg_status st;
};

struct sgv_display {
	struct sgv_world *w;
	const struct sgv_opts *o;
	sg_wall *wall;
	sg_pipe *p0;
	int nhelp;
	struct helper *help;
	pthread_barrier_t start, end;
	int quit;             /* set before a start barrier: helpers leave */
};

static void pipe_config(const struct sgv_opts *o, sg_pipe_config *c, int w, int h)
{
	sg_pipe_config_default(c, w, h);
	c->mode = o->mode;
	c->stereo = o->stereo;
	c->retained = o->retained;
}

static void *helper_main(void *arg)
{
	struct helper *h = arg;
	struct sgv_display *d = h->d;
	sg_pipe_config c;
	pipe_config(d->o, &c, d->o->width, d->o->height);
	h->st = sg_pipe_create(d->w->s, &c, &h->p);
	pthread_barrier_wait(&d->end); /* created (or not) */
	for (;;) {
		pthread_barrier_wait(&d->start);
		if (d->quit)
			break;
		if (h->p && h->st == SG_OK)
			h->st = sg_pipe_frame(h->p, d->w->root);
		pthread_barrier_wait(&d->end);
	}
	if (h->p) {
		sg_pipe_flush(h->p);
		sg_pipe_destroy(h->p);
	}
	return NULL;
}

int sgv_display_create(struct sgv_display **out, struct sgv_world *w, const struct sgv_opts *o)
{
	struct sgv_display *d = calloc(1, sizeof *d);
	sg_pipe_config c;
	int i;
	*out = NULL;
	if (!d)
		return SGV_FAIL;
	d->w = w;
	d->o = o;
	if (o->cols) {
		sg_wall_config wc;
		sg_wall_config_default(&wc, o->cols, o->rows, o->width / o->cols, o->height / o->rows);
		pipe_config(o, &wc.pipe, wc.tile_width, wc.tile_height);
		if (sg_wall_create(w->s, &wc, &d->wall) != SG_OK) {
			fprintf(stderr, "sgview: cannot create the wall: %s\n", sg_errmsg());
			free(d);
			return SGV_FAIL;
		}
		*out = d;
		return SGV_OK;
	}
	pipe_config(o, &c, o->width, o->height);
	if (sg_pipe_create(w->s, &c, &d->p0) != SG_OK) {
		fprintf(stderr, "sgview: cannot create a pipe: %s\n", sg_errmsg());
		free(d);
		return SGV_FAIL;
	}
	*out = d;
	if (o->pipes < 2)
		return SGV_OK;
	d->help = calloc((size_t)o->pipes - 1, sizeof *d->help);
	if (!d->help)
		return SGV_FAIL;
	pthread_barrier_init(&d->start, NULL, (unsigned)o->pipes);
	pthread_barrier_init(&d->end, NULL, (unsigned)o->pipes);
	for (i = 0; i < o->pipes - 1; i++) {
		d->help[i].d = d;
		d->help[i].idx = i + 1;
		if (pthread_create(&d->help[i].t, NULL, helper_main, &d->help[i])) {
			/* The barriers count every pipe: without the thread, none can run. */
			fprintf(stderr, "sgview: cannot start a pipe thread\n");
			exit(SGV_FAIL);
		}
		d->nhelp++;
	}
	pthread_barrier_wait(&d->end);
	for (i = 0; i < d->nhelp; i++)
		if (d->help[i].st != SG_OK) {
			fprintf(stderr, "sgview: cannot create pipe %d: %s\n", i + 1, sg_strerror(d->help[i].st));
			return SGV_FAIL;
		}
	return SGV_OK;
}

sg_status sgv_display_frame(struct sgv_display *d)
{
	sg_status st;
	int i;
	if (d->wall)
		return sg_wall_frame(d->wall, d->w->root);
	if (d->nhelp)
		pthread_barrier_wait(&d->start);
	st = sg_pipe_frame(d->p0, d->w->root);
	if (d->nhelp) {
		pthread_barrier_wait(&d->end);
		for (i = 0; i < d->nhelp && st == SG_OK; i++)
			st = d->help[i].st;
	}
	return st;
}

sg_status sgv_display_flush(struct sgv_display *d)
{
	return d->wall ? sg_wall_flush(d->wall) : sg_pipe_flush(d->p0);
}

sg_status sgv_display_image(struct sgv_display *d, int eye, sg_image *out)
{
	return d->wall ? sg_wall_read_image(d->wall, out) : sg_pipe_read_image(d->p0, eye, out);
}

void sgv_display_stages(struct sgv_display *d, double *view_ns, double *render_ns)
{
	*view_ns = *render_ns = 0;
	if (d->wall) {
		sg_wall_stats ws;
		if (sg_wall_stats_get(d->wall, &ws) == SG_OK)
			*render_ns = (double)ws.render_ns;
	} else {
		sg_pipe_stats ps;
		if (sg_pipe_stats_get(d->p0, &ps) == SG_OK) {
			*view_ns = (double)ps.view_ns;
			*render_ns = (double)ps.render_ns;
		}
	}
}

const char *sgv_display_describe(struct sgv_display *d, char *buf, size_t cap)
{
	static const char *const mode[] = {"serial", "multistage", "parallel", "viewparallel"};
	static const char *const stereo[] = {"mono", "anaglyph", "pair"};
	const struct sgv_opts *o = d->o;
	if (d->wall)
		snprintf(buf, cap, "wall of %dx%d tiles of %dx%d", o->cols, o->rows, o->width / o->cols,
		         o->height / o->rows);
	else
		snprintf(buf, cap, "%d pipe%s of %dx%d", o->pipes, o->pipes > 1 ? "s" : "", o->width, o->height);
	snprintf(buf + strlen(buf), cap - strlen(buf), ", %s, %s, %s", mode[o->mode], stereo[o->stereo],
	         o->retained == SG_RETAINED_BUFFERS ? "vbo" : "display lists");
	return buf;
}

void sgv_display_destroy(struct sgv_display *d)
{
	int i;
	if (!d)
		return;
	if (d->wall)
		sg_wall_destroy(d->wall);
	if (d->nhelp) {
		d->quit = 1;
		pthread_barrier_wait(&d->start);
		for (i = 0; i < d->nhelp; i++)
			pthread_join(d->help[i].t, NULL);
		pthread_barrier_destroy(&d->start);
		pthread_barrier_destroy(&d->end);
	}
	free(d->help);
	if (d->p0) {
		sg_pipe_flush(d->p0);
		sg_pipe_destroy(d->p0);
	}
	free(d);
}
