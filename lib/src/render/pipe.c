/*
 * pipe.c — pipes: the GL context (platform.h), the stage threads of each
 * processing mode (paper Table 2), read-back, statistics.
 *
 * Who touches what:
 *   - the GL context, the context cache and rstats: only the thread that
 *     renders (the caller in serial, multistage and view-parallel modes;
 *     the pipe's render thread in multistage-parallel).  The context is
 *     created, used and destroyed in that thread, and released before it is
 *     destroyed (shared/notes/osmesa.md).
 *   - a draw list: the view stage fills it, then the render stage reads
 *     it; the hand-over is a stage thread's job post/completion (mutex), so
 *     the two never touch one list at once.  Two lists suffice: in the
 *     latency modes view N fills one while render N-1 reads the other.
 *   - the deletion queue: the reclaimer pushes (listener), the render
 *     stage pops, under delq_mtx.
 *   - images and stats: under their mutexes, written at frame end.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "platform.h"
#include "render.h"

void sg_pipe_config_default(sg_pipe_config *c, int width, int height)
{
	if (!c)
		return;
	memset(c, 0, sizeof *c);
	c->width = width;
	c->height = height;
	c->mode = SG_MODE_MULTISTAGE;
	c->passes = SG_PASS_ALL;
	c->stereo = SG_STEREO_MONO;
	c->retained = SG_RETAINED_DISPLAY_LISTS;
	c->clear[3] = 1;
	c->delete_budget = 256;
	c->platform = SG_PLATFORM_AUTO;
	c->device = -1;
}

/* ---------------------------------------------------------- stage threads */
static void *stage_main(void *arg)
{
	struct sg_pipe *p = ((void **)arg)[0];
	struct sgi_stage_thread *t = ((void **)arg)[1];
	sgi_free(arg);
	pthread_mutex_lock(&t->mtx);
	for (;;) {
		while (!t->job && !t->stop)
			pthread_cond_wait(&t->cond, &t->mtx);
		if (t->job) {
			void (*job)(struct sg_pipe *, void *) = t->job;
			void *a = t->arg;
			pthread_mutex_unlock(&t->mtx);
			job(p, a);
			pthread_mutex_lock(&t->mtx);
			t->job = NULL;
			t->busy = 0;
			pthread_cond_broadcast(&t->cond);
			continue;
		}
		break;
	}
	pthread_mutex_unlock(&t->mtx);
	return NULL;
}

static int stage_start(struct sg_pipe *p, struct sgi_stage_thread *t)
{
	void **arg = sgi_malloc(2 * sizeof *arg);
	if (!arg)
		return -1;
	arg[0] = p;
	arg[1] = t;
	if (pthread_mutex_init(&t->mtx, NULL) || pthread_cond_init(&t->cond, NULL) ||
	    pthread_create(&t->th, NULL, stage_main, arg)) {
		sgi_free(arg);
		return -1;
	}
	t->started = 1;
	return 0;
}

static void stage_post(struct sgi_stage_thread *t, void (*job)(struct sg_pipe *, void *), void *a)
{
	pthread_mutex_lock(&t->mtx);
	while (t->busy)
		pthread_cond_wait(&t->cond, &t->mtx);
	t->job = job;
	t->arg = a;
	t->busy = 1;
	pthread_cond_broadcast(&t->cond);
	pthread_mutex_unlock(&t->mtx);
}

static void stage_wait(struct sgi_stage_thread *t)
{
	if (!t->started)
		return;
	pthread_mutex_lock(&t->mtx);
	while (t->busy)
		pthread_cond_wait(&t->cond, &t->mtx);
	pthread_mutex_unlock(&t->mtx);
}

static void stage_stop(struct sgi_stage_thread *t)
{
	if (!t->started)
		return;
	pthread_mutex_lock(&t->mtx);
	while (t->busy)
		pthread_cond_wait(&t->cond, &t->mtx);
	t->stop = 1;
	pthread_cond_broadcast(&t->cond);
	pthread_mutex_unlock(&t->mtx);
	pthread_join(t->th, NULL);
	pthread_cond_destroy(&t->cond);
	pthread_mutex_destroy(&t->mtx);
	t->started = 0;
}

/* ------------------------------------------------------------ GL context */
static sg_status gl_create(struct sg_pipe *p)
{
	sg_status st = sgi_plat_create(&p->plat, p->platform, p->device, p->cfg.width, p->cfg.height, p->buf);
	if (st)
		return st;
	p->glf = &p->plat->gl;
	p->platform = p->plat->kind;
	return sgi_gl_init(p);
}

static void gl_destroy(struct sg_pipe *p)
{
	if (!p->plat)
		return;
	sgi_make_current(p);
	sgi_gl_delete_all(p);
	sgi_plat_note_names_left((int)sgi_gl_names_alive(p));
	sgi_plat_destroy(p->plat);
	p->plat = NULL;
}

/* Several pipes may share one thread (serial, multistage, view-parallel
 * modes): make ours current before any GL call.  Cheap when it already is. */
void sgi_make_current(struct sg_pipe *p) { sgi_plat_make_current(p->plat); }

static void job_gl_create(struct sg_pipe *p, void *a) { *(sg_status *)a = gl_create(p); }
static void job_gl_destroy(struct sg_pipe *p, void *a)
{
	(void)a;
	gl_destroy(p);
}

/* -------------------------------------------------------- deletion queue */
static void on_slot_free(void *arg, int kind, uint32_t idx, uint32_t gen)
{
	struct sg_pipe *p = arg;
	if (kind == SGI_K_NODE)
		return;
	pthread_mutex_lock(&p->delq_mtx);
	if (p->ndelq == p->capdelq) {
		uint32_t nc = p->capdelq ? 2 * p->capdelq : 256;
		struct sgi_delq_item *nq = sgi_realloc(p->delq, nc * sizeof *nq);
		if (!nq) {
			/* Dropping the item leaks nothing for good: the entry is
			 * rebuilt or deleted when its slot is drawn again, and the
			 * pipe's teardown deletes everything. */
			pthread_mutex_unlock(&p->delq_mtx);
			return;
		}
		p->delq = nq;
		p->capdelq = nc;
	}
	p->delq[p->ndelq].kind = (uint8_t)kind;
	p->delq[p->ndelq].idx = idx;
	p->delq[p->ndelq].gen = gen;
	p->ndelq++;
	pthread_mutex_unlock(&p->delq_mtx);
}

/* -------------------------------------------------------------- frames */
static void frame_done(struct sg_pipe *p, struct sgi_dlist *d, uint64_t render_ns)
{
	sgi_pin_clear(p->s, d->pin); /* everything this list referenced may go */
	p->rstats.frames++;
	p->rstats.draws = d->draws;
	p->rstats.culled = d->culled;
	p->rstats.errors += d->errors;
	p->rstats.view_ns = d->view_ns;
	p->rstats.render_ns = render_ns;
	p->rstats.seq = d->seq;
	{
		uint64_t n = 0;
		int c;
		for (c = 0; c < d->nchan; c++)
			n += d->ch[c].opaque.n + d->ch[c].overlay.n + d->ch[c].ntrans;
		p->rstats.dl_entries = n;
	}
	pthread_mutex_lock(&p->stats_mtx);
	p->stats = p->rstats;
	pthread_mutex_unlock(&p->stats_mtx);
}

static void render_list(struct sg_pipe *p, struct sgi_dlist *d)
{
	uint64_t t0 = sgi_now_ns();
	int c;
	sgi_make_current(p);
	if (d->status == SG_ESTALE) { /* root gone: nothing drawn, keep last image */
		sgi_exec_drain(p);
		sgi_pin_clear(p->s, d->pin);
		return;
	}
	for (c = 0; c < d->nchan; c++) {
		sgi_render_channel(p, d, c);
		if (p->cfg.stereo == SG_STEREO_PAIR)
			sgi_publish_image(p, c);
	}
	if (p->cfg.stereo != SG_STEREO_PAIR)
		sgi_publish_image(p, 0);
	frame_done(p, d, sgi_now_ns() - t0);
}

static void job_view(struct sg_pipe *p, void *a)
{
	sgi_view_stage(p, a, p->root, &sgi_dl_builder);
}

static void job_render(struct sg_pipe *p, void *a) { render_list(p, a); }

/*
 * The backend's frame policy (sync.h): with exclusive frames the caller's
 * thread holds a reader section from the frame's begin to its wait, and the
 * pipe's stage threads work under it.
 */
static void frame_section_begin(struct sg_pipe *p)
{
	if (sgi_sync_frame_exclusive()) {
		p->frame_snap = sgi_core_read_begin(p->s);
		p->frame_locked = 1;
	}
}

static void frame_section_end(struct sg_pipe *p)
{
	if (p->frame_locked) {
		p->frame_locked = 0;
		sgi_core_read_end(p->s);
	}
}

static sg_status check_owner(struct sg_pipe *p, const char *fn)
{
	if (!p)
		return sgi_err(SG_EINVAL, "%s: pipe is NULL", fn);
	if (!pthread_equal(pthread_self(), p->owner))
		return sgi_err(SG_ETHREAD, "%s: pipe used from a thread other than its creator", fn);
	return SG_OK;
}

static sg_status list_status(struct sgi_dlist *d, const char *fn)
{
	if (d->status == SG_ESTALE)
		return sgi_err(SG_ESTALE, "%s: root node is stale or invalid", fn);
	if (d->status == SG_ENOMEM)
		return sgi_err(SG_ENOMEM, "%s: draw list incomplete (out of memory)", fn);
	return SG_OK;
}

sg_status sg_pipe_frame_begin(sg_pipe *p, sg_node root)
{
	sg_status st;
	struct sgi_dlist *d;
	struct sgi_serial_sink serial;
	if ((st = check_owner(p, "sg_pipe_frame_begin")))
		return st;
	if (p->in_frame)
		return sgi_err(SG_ESTATE, "sg_pipe_frame_begin: the previous frame was not waited for");
	if (sgi_self()->txn || sgi_self()->rdepth)
		return sgi_err(SG_ESTATE, "sg_pipe_frame_begin: inside a transaction or reader section");
	p->in_frame = 1;
	p->root = root;
	frame_section_begin(p);
	d = &p->dl[p->cur];
	d->frame = ++p->frame_no;
	d->want = p->want_snap;
	p->want_snap = 0;
	switch (p->cfg.mode) {
	case SG_MODE_SERIAL:
		/* Draws as it goes; a stereo pair's eyes are published by the
		 * serial executor after each channel (stage.c). */
		sgi_make_current(p);
		sgi_serial_sink_init(&serial, p);
		sgi_view_stage(p, d, root, &serial.sink);
		if (d->status != SG_ESTALE) {
			if (p->cfg.stereo != SG_STEREO_PAIR)
				sgi_publish_image(p, 0);
			frame_done(p, d, 0);
		} else {
			sgi_exec_drain(p);
			sgi_pin_clear(p->s, d->pin);
		}
		p->frame_status = list_status(d, "sg_pipe_frame");
		break;
	case SG_MODE_MULTISTAGE:
		sgi_view_stage(p, d, root, &sgi_dl_builder);
		render_list(p, d);
		p->frame_status = list_status(d, "sg_pipe_frame");
		break;
	case SG_MODE_MULTISTAGE_PARALLEL:
		stage_post(&p->viewer, job_view, d);
		if (p->pending_render >= 0)
			stage_post(&p->renderer, job_render, &p->dl[p->pending_render]);
		break;
	case SG_MODE_VIEW_PARALLEL:
		stage_post(&p->viewer, job_view, d);
		if (p->pending_render >= 0)
			render_list(p, &p->dl[p->pending_render]);
		break;
	default:
		break;
	}
	if (p->cfg.mode == SG_MODE_SERIAL || p->cfg.mode == SG_MODE_MULTISTAGE)
		frame_section_end(p);
	return SG_OK;
}

sg_status sgi_pipe_frame_at(sg_pipe *p, sg_node root, uint64_t snap)
{
	sg_status st;
	if ((st = check_owner(p, "sg_pipe_frame")))
		return st;
	p->want_snap = snap;
	st = sg_pipe_frame(p, root);
	p->want_snap = 0;
	return st;
}

sg_status sg_pipe_wait(sg_pipe *p)
{
	sg_status st;
	if ((st = check_owner(p, "sg_pipe_wait")))
		return st;
	if (!p->in_frame)
		return sgi_err(SG_ESTATE, "sg_pipe_wait: no frame begun");
	if (p->cfg.mode == SG_MODE_MULTISTAGE_PARALLEL || p->cfg.mode == SG_MODE_VIEW_PARALLEL) {
		stage_wait(&p->viewer);
		stage_wait(&p->renderer);
		p->frame_status = list_status(&p->dl[p->cur], "sg_pipe_frame");
		p->pending_render = p->cur;
		p->cur ^= 1;
		frame_section_end(p);
	}
	p->in_frame = 0;
	return p->frame_status;
}

sg_status sg_pipe_frame(sg_pipe *p, sg_node root)
{
	sg_status st = sg_pipe_frame_begin(p, root);
	if (st)
		return st;
	return sg_pipe_wait(p);
}

sg_status sg_pipe_flush(sg_pipe *p)
{
	sg_status st;
	if ((st = check_owner(p, "sg_pipe_flush")))
		return st;
	if (p->in_frame)
		return sgi_err(SG_ESTATE, "sg_pipe_flush: a frame is begun and not waited for");
	if (p->pending_render < 0)
		return SG_OK;
	if (sgi_self()->txn || sgi_self()->rdepth)
		return sgi_err(SG_ESTATE, "sg_pipe_flush: inside a transaction or reader section");
	frame_section_begin(p); /* rendering, as a frame does */
	if (p->cfg.mode == SG_MODE_MULTISTAGE_PARALLEL) {
		stage_post(&p->renderer, job_render, &p->dl[p->pending_render]);
		stage_wait(&p->renderer);
	} else
		render_list(p, &p->dl[p->pending_render]);
	frame_section_end(p);
	p->pending_render = -1;
	return SG_OK;
}

/* ------------------------------------------------------------ lifecycle */
static sg_status check_config(const sg_pipe_config *c, sg_platform *platform, int *device)
{
	int dw = c->display_width ? c->display_width : c->width;
	int dh = c->display_height ? c->display_height : c->height;
	const char *drv = getenv("GALLIUM_DRIVER");
	if (c->width < 1 || c->height < 1 || c->width > 8192 || c->height > 8192)
		return sgi_err(SG_EINVAL, "sg_pipe_create: size %dx%d outside 1..8192", c->width, c->height);
	if (c->tile_x < 0 || c->tile_y < 0 || c->tile_x + c->width > dw || c->tile_y + c->height > dh ||
	    dw > 65536 || dh > 65536)
		return sgi_err(SG_EINVAL, "sg_pipe_create: tile does not lie inside the display");
	if ((unsigned)c->mode >= SG_MODE_COUNT || (unsigned)c->stereo > SG_STEREO_PAIR ||
	    (unsigned)c->retained > SG_RETAINED_BUFFERS || (c->passes & ~(uint32_t)SG_PASS_ALL) || c->delete_budget < 0)
		return sgi_err(SG_EINVAL, "sg_pipe_create: bad mode, stereo, retained, passes or budget");
	for (int i = 0; i < 4; i++)
		if (!isfinite(c->clear[i]))
			return sgi_err(SG_EINVAL, "sg_pipe_create: clear colour is not finite");
	/* Mesa crashes on an unknown driver name instead of failing. */
	if (drv && strcmp(drv, "llvmpipe") && strcmp(drv, "softpipe"))
		return sgi_err(SG_EGL, "sg_pipe_create: GALLIUM_DRIVER=%s is not llvmpipe or softpipe", drv);
	return sgi_plat_resolve(c, platform, device, "sg_pipe_create");
}

static void pipe_free(struct sg_pipe *p)
{
	int i;
	for (i = 0; i < 2; i++) {
		if (p->dl[i].pin >= 0)
			sgi_pin_release(p->s, p->dl[i].pin);
		sgi_dlist_free(&p->dl[i]);
		sg_image_free(&p->img[i]);
	}
	sgi_free(p->delq);
	sgi_free(p->buf);
	pthread_mutex_destroy(&p->delq_mtx);
	pthread_mutex_destroy(&p->img_mtx);
	pthread_mutex_destroy(&p->stats_mtx);
	sgi_free(p);
}

sg_status sg_pipe_create(sg_scene *s, const sg_pipe_config *cfg, sg_pipe **out)
{
	struct sg_pipe *p;
	sg_status st;
	sg_platform platform;
	int i, device;
	if (!s || !cfg || !out)
		return sgi_err(SG_EINVAL, "sg_pipe_create: NULL argument");
	if ((st = check_config(cfg, &platform, &device)))
		return st;
	sgi_malloc_tune(cfg); /* before the first context: llvmpipe's threads start with it */
	if (!(p = sgi_calloc(1, sizeof *p)))
		return sgi_err(SG_ENOMEM, "sg_pipe_create");
	p->s = s;
	p->cfg = *cfg;
	p->platform = platform;
	p->device = device;
	if (!p->cfg.display_width)
		p->cfg.display_width = cfg->width;
	if (!p->cfg.display_height)
		p->cfg.display_height = cfg->height;
	if (!p->cfg.passes)
		p->cfg.passes = SG_PASS_ALL;
	p->owner = pthread_self();
	p->pending_render = -1;
	p->dl[0].pin = p->dl[1].pin = -1;
	pthread_mutex_init(&p->delq_mtx, NULL);
	pthread_mutex_init(&p->img_mtx, NULL);
	pthread_mutex_init(&p->stats_mtx, NULL);
	if (!(p->buf = sgi_malloc((size_t)cfg->width * cfg->height * 4))) {
		pipe_free(p);
		return sgi_err(SG_ENOMEM, "sg_pipe_create");
	}
	for (i = 0; i < 2; i++)
		if ((st = sgi_pin_acquire(s, &p->dl[i].pin))) {
			pipe_free(p);
			return st;
		}
	if (p->cfg.mode == SG_MODE_MULTISTAGE_PARALLEL || p->cfg.mode == SG_MODE_VIEW_PARALLEL) {
		if (stage_start(p, &p->viewer)) {
			pipe_free(p);
			return sgi_err(SG_ENOMEM, "sg_pipe_create: cannot start the view thread");
		}
	}
	if (p->cfg.mode == SG_MODE_MULTISTAGE_PARALLEL) {
		if (stage_start(p, &p->renderer)) {
			stage_stop(&p->viewer);
			pipe_free(p);
			return sgi_err(SG_ENOMEM, "sg_pipe_create: cannot start the render thread");
		}
		stage_post(&p->renderer, job_gl_create, &st);
		stage_wait(&p->renderer);
	} else
		st = gl_create(p);
	if (st == SG_OK)
		st = sgi_listener_add(s, on_slot_free, p);
	if (st) {
		if (p->cfg.mode == SG_MODE_MULTISTAGE_PARALLEL) {
			stage_post(&p->renderer, job_gl_destroy, NULL);
			stage_stop(&p->renderer);
		} else
			gl_destroy(p);
		stage_stop(&p->viewer);
		pipe_free(p);
		return st;
	}
	atomic_fetch_add(&s->pipes, 1);
	*out = p;
	return SG_OK;
}

sg_status sg_pipe_destroy(sg_pipe *p)
{
	sg_status st;
	if (!p)
		return SG_OK;
	if ((st = check_owner(p, "sg_pipe_destroy")))
		return st;
	if (p->in_frame)
		sg_pipe_wait(p);
	stage_wait(&p->viewer);
	stage_wait(&p->renderer);
	/* No more notifications: from here the deletion queue is ours alone. */
	sgi_listener_remove(p->s, on_slot_free, p);
	if (p->cfg.mode == SG_MODE_MULTISTAGE_PARALLEL) {
		stage_post(&p->renderer, job_gl_destroy, NULL);
		stage_stop(&p->renderer);
	} else
		gl_destroy(p);
	stage_stop(&p->viewer);
	atomic_fetch_sub(&p->s->pipes, 1);
	pipe_free(p);
	return SG_OK;
}

/* Into out's own buffer when it is one of the pipe's size, else into a
 * new one (sgi_image_fit). */
sg_status sg_pipe_read_image(sg_pipe *p, int eye, sg_image *out)
{
	sg_status st;
	if ((st = check_owner(p, "sg_pipe_read_image")))
		return st;
	if (!out || eye < 0 || eye > 1 || (eye == 1 && p->cfg.stereo != SG_STEREO_PAIR))
		return sgi_err(SG_EINVAL, "sg_pipe_read_image: out is NULL or eye %d not drawn", eye);
	pthread_mutex_lock(&p->img_mtx);
	if (!(p->have_img & (1 << eye)))
		st = sgi_err(SG_ENOENT, "sg_pipe_read_image: no image completed yet");
	else if (!(st = sgi_image_fit(out, p->cfg.width, p->cfg.height)))
		memcpy(out->rgba, p->img[eye].rgba, (size_t)p->cfg.width * p->cfg.height * 4);
	pthread_mutex_unlock(&p->img_mtx);
	return st;
}

sg_status sg_pipe_stats_get(sg_pipe *p, sg_pipe_stats *out)
{
	if (!p || !out)
		return sgi_err(SG_EINVAL, "sg_pipe_stats_get: NULL argument");
	pthread_mutex_lock(&p->stats_mtx);
	*out = p->stats;
	pthread_mutex_unlock(&p->stats_mtx);
	return SG_OK;
}

sg_platform sg_pipe_platform(const sg_pipe *p) { return p ? p->platform : SG_PLATFORM_AUTO; }
