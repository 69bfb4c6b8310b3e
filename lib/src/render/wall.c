/*
 * wall.c — tiled displays: a thread per tile, one snapshot per frame.
 *
 * Frame accuracy across tiles: the wall takes one snapshot S (or, with a
 * cluster, all ranks agree on S) and pins it before any tile starts; each
 * tile's view stage draws S exactly (render.h: dlist.want) and sets its own
 * pin while the wall's is still held, so nothing S needs can be reclaimed
 * in between.  The wall's pin is dropped once every tile's frame returned.
 *
 * A tile's pipe is created, used and destroyed in the tile's thread (a GL
 * context stays in one thread); the wall hands it frames through `go` and
 * collects them through `done`, both under w->mtx.  A process with one
 * tile (a rank of a cluster, usually) runs it in the wall's own thread:
 * handing each frame to another thread and back cost two wake-ups a frame,
 * each a scheduling delay on a machine shared by several ranks.
 */
#include <stdio.h>
#include <stdlib.h>

#include "../cluster_hooks.h"
#include "render.h"
#include "sg/wall.h"

enum { CMD_NONE = 0, CMD_FRAME, CMD_FLUSH, CMD_QUIT };

struct tile {
	struct sg_wall *w;
	int id;            /* row-major index on the wall */
	pthread_t th;
	sg_pipe *pipe;
	sg_status st;
	char msg[256];     /* sg_errmsg() in the tile's thread when st failed */
	sg_image *img;     /* its last image: w->imgs[its index] */
	uint64_t seen;     /* last command number done */
	int inline_;       /* runs in the wall's thread (the only tile) */
};

struct sg_wall {
	sg_scene *s;
	sg_wall_config cfg;
	pthread_t owner;
	int rank, ranks;
	int n;             /* this process's tiles */
	struct tile *t;
	sg_image *imgs;    /* n per set: each tile's image, reused frame to frame */
	int sets, cur;     /* image sets (latency + 1, a ring), the one this
	                      frame fills */
	int posted;        /* swaps in flight: the sets before cur's */
	int *ids;          /* n: each tile's place on the wall */
	int pin;
	pthread_mutex_t mtx;
	pthread_cond_t go, done;
	int cmd;
	uint64_t cmd_no;   /* under mtx */
	int ndone;         /* under mtx */
	sg_node root;
	uint64_t snap;
	sg_image img;      /* the whole wall */
	int have_img;
	/* Which snapshot the images show.  With the tiles in a latency mode
	 * (multistage-parallel, view-parallel) a frame's call completes the
	 * previous frame's image: `inflight` is the snapshot still in the
	 * pipes.  set_seq[k]: the snapshot image set k shows, 0 for none. */
	int pipelined, have_inflight;
	uint64_t inflight;
	uint64_t *set_seq;
	sg_wall_stats st;
};

void sg_wall_config_default(sg_wall_config *cfg, int cols, int rows, int tile_width, int tile_height)
{
	if (!cfg)
		return;
	memset(cfg, 0, sizeof *cfg);
	cfg->cols = cols;
	cfg->rows = rows;
	cfg->tile_width = tile_width;
	cfg->tile_height = tile_height;
	sg_pipe_config_default(&cfg->pipe, tile_width, tile_height);
	cfg->gather = 1;
}

static void tile_report(struct tile *t, sg_status st, uint64_t no)
{
	struct sg_wall *w = t->w;
	pthread_mutex_lock(&w->mtx);
	t->st = st;
	if (st) /* read by the wall's thread under mtx (run_tiles) */
		snprintf(t->msg, sizeof t->msg, "%s", sg_errmsg());
	t->seen = no;
	w->ndone++;
	pthread_cond_broadcast(&w->done);
	pthread_mutex_unlock(&w->mtx);
}

static sg_status tile_open(struct tile *t)
{
	struct sg_wall *w = t->w;
	sg_pipe_config pc = w->cfg.pipe;
	pc.width = w->cfg.tile_width;
	pc.height = w->cfg.tile_height;
	pc.display_width = w->cfg.cols * w->cfg.tile_width;
	pc.display_height = w->cfg.rows * w->cfg.tile_height;
	pc.tile_x = (t->id % w->cfg.cols) * w->cfg.tile_width;
	pc.tile_y = (t->id / w->cfg.cols) * w->cfg.tile_height;
	return sg_pipe_create(w->s, &pc, &t->pipe);
}

static sg_status tile_frame(struct tile *t, int cmd)
{
	struct sg_wall *w = t->w;
	sg_status st = cmd == CMD_FLUSH ? sg_pipe_flush(t->pipe) : sgi_pipe_frame_at(t->pipe, w->root, w->snap);
	if (st == SG_OK) {
		st = sg_pipe_read_image(t->pipe, 0, t->img); /* t->img's buffer kept */
		if (st == SG_ENOENT) /* a latency mode's first frame: nothing yet */
			st = SG_OK;
	}
	return st;
}

static void *tile_main(void *arg)
{
	struct tile *t = arg;
	struct sg_wall *w = t->w;
	uint64_t no = 0;
	sg_status st = tile_open(t);
	tile_report(t, st, 0);
	if (st)
		return NULL;
	for (;;) {
		int cmd;
		pthread_mutex_lock(&w->mtx);
		while (w->cmd_no == no)
			pthread_cond_wait(&w->go, &w->mtx);
		no = w->cmd_no;
		cmd = w->cmd;
		pthread_mutex_unlock(&w->mtx);
		if (cmd == CMD_QUIT)
			break;
		tile_report(t, tile_frame(t, cmd), no);
	}
	sg_pipe_destroy(t->pipe);
	t->pipe = NULL;
	return NULL;
}

/* Runs a command on every tile and waits for all; the first error wins. */
static sg_status run_tiles(struct sg_wall *w, int cmd)
{
	sg_status st = SG_OK;
	int i;
	if (w->n == 1 && w->t[0].inline_) {
		if (cmd == CMD_QUIT) {
			sg_pipe_destroy(w->t[0].pipe);
			w->t[0].pipe = NULL;
			return SG_OK;
		}
		return w->t[0].st = tile_frame(&w->t[0], cmd); /* its message is this thread's already */
	}
	pthread_mutex_lock(&w->mtx);
	w->cmd = cmd;
	w->cmd_no++;
	w->ndone = 0;
	pthread_cond_broadcast(&w->go);
	if (cmd != CMD_QUIT)
		while (w->ndone < w->n)
			pthread_cond_wait(&w->done, &w->mtx);
	/* The first failing tile's status and its message: sg_errmsg() is
	 * per thread, and the tile's was set in its own. */
	for (i = 0; cmd != CMD_QUIT && i < w->n; i++)
		if (w->t[i].st && !st)
			st = sgi_err_relay(w->t[i].st, w->t[i].msg);
	pthread_mutex_unlock(&w->mtx);
	return st;
}

static void stop_tiles(struct sg_wall *w, int started)
{
	int i;
	run_tiles(w, CMD_QUIT);
	for (i = 0; i < started; i++)
		if (!w->t[i].inline_)
			pthread_join(w->t[i].th, NULL);
}

static const struct sgi_cluster_hooks *hooks(struct sg_wall *w) { return w->cfg.cluster ? w->cfg.cluster->hooks : NULL; }

/* Bad geometry, latency or stereo, or a cluster that cannot take this
 * wall: a message and its status; SG_OK otherwise. */
static sg_status check_wall_config(const sg_wall_config *cfg)
{
	/* Without overflow: each factor is bounded before any product (cols *
	 * rows in int took 65536 x 65536 for 0 tiles).  The wall's pixels per
	 * side are bounded as a pipe's display is (65536), so its image is at
	 * most 65536^2 * 4 bytes, counted in size_t. */
	if (cfg->cols < 1 || cfg->rows < 1 || cfg->cols > 256 || cfg->rows > 256 || cfg->cols * cfg->rows > 256 ||
	    cfg->tile_width < 1 || cfg->tile_height < 1 || cfg->tile_width > 8192 || cfg->tile_height > 8192 ||
	    cfg->cols * cfg->tile_width > 65536 || cfg->rows * cfg->tile_height > 65536)
		return sgi_err(SG_EINVAL, "sg_wall_create: bad wall geometry %dx%d tiles of %dx%d (at most 256 tiles, "
		              "8192 pixels a tile side, 65536 a wall side)", cfg->cols, cfg->rows, cfg->tile_width,
		              cfg->tile_height);
	if (cfg->latency < 0 || cfg->latency > SG_WALL_LATENCY_MAX)
		return sgi_err(SG_EINVAL, "sg_wall_create: latency %d (0 to %d)", cfg->latency, SG_WALL_LATENCY_MAX);
	if (cfg->pipe.stereo == SG_STEREO_PAIR)
		return sgi_err(SG_EINVAL, "sg_wall_create: stereo pairs are not supported on a wall (use anaglyph)");
	/* Every rank has the same walls, so every rank answers the same here. */
	if (cfg->cluster && (cfg->cluster->pipelined || (cfg->latency > 0 && cfg->cluster->walls > 0)))
		return sgi_err(SG_EBUSY, "sg_wall_create: a wall with latency > 0 must be its cluster's only wall "
		                        "(its collectives in flight are the cluster's)");
	return SG_OK;
}

static void wall_free(struct sg_wall *w)
{
	sgi_free(w->set_seq);
	sgi_free(w->t);
	sgi_free(w->imgs);
	sgi_free(w->ids);
	sgi_free(w);
}

/* The wall and its tables for this rank's tiles (no pipe yet); NULL
 * without memory or a pin. */
static struct sg_wall *wall_alloc(sg_scene *s, const sg_wall_config *cfg)
{
	struct sg_wall *w;
	int i, id;
	if (!(w = sgi_calloc(1, sizeof *w)))
		return NULL;
	w->s = s;
	w->cfg = *cfg;
	w->owner = pthread_self();
	w->ranks = 1;
	if (cfg->cluster) {
		w->rank = hooks(w)->rank(cfg->cluster);
		w->ranks = hooks(w)->size(cfg->cluster);
	}
	for (id = w->rank; id < cfg->cols * cfg->rows; id += w->ranks)
		w->n++;
	w->t = sgi_calloc(w->n ? (size_t)w->n : 1, sizeof *w->t);
	w->sets = cfg->cluster ? cfg->latency + 1 : 1;
	w->imgs = sgi_calloc(w->n ? (size_t)(w->n * w->sets) : 1, sizeof *w->imgs);
	w->ids = sgi_calloc(w->n ? (size_t)w->n : 1, sizeof *w->ids);
	w->set_seq = sgi_calloc((size_t)w->sets, sizeof *w->set_seq);
	w->pipelined = cfg->pipe.mode == SG_MODE_MULTISTAGE_PARALLEL || cfg->pipe.mode == SG_MODE_VIEW_PARALLEL;
	if (!w->t || !w->imgs || !w->ids || !w->set_seq || sgi_pin_acquire(s, &w->pin) != SG_OK) {
		wall_free(w);
		return NULL;
	}
	pthread_mutex_init(&w->mtx, NULL);
	pthread_cond_init(&w->go, NULL);
	pthread_cond_init(&w->done, NULL);
	for (i = 0; i < w->n; i++) {
		w->t[i].w = w;
		w->t[i].id = w->ids[i] = w->rank + i * w->ranks;
		w->t[i].img = &w->imgs[i];
	}
	return w;
}

/* Opens the tiles' pipes, one at a time: each waits for the last, so that
 * a failure leaves no half-made tile behind.  *started: how many tiles
 * run (for stop_tiles). */
static sg_status open_tiles(struct sg_wall *w, int *started)
{
	sg_status st = SG_OK;
	int i;
	*started = 0;
	if (w->n == 1) {
		w->t[0].inline_ = 1;
		if ((st = tile_open(&w->t[0])) == SG_OK)
			*started = 1;
		return st;
	}
	for (i = 0; i < w->n && !st; i++) {
		pthread_mutex_lock(&w->mtx);
		w->ndone = 0;
		pthread_mutex_unlock(&w->mtx);
		if (pthread_create(&w->t[i].th, NULL, tile_main, &w->t[i]) != 0)
			return sgi_err(SG_ENOMEM, "sg_wall_create: no thread for tile %d", w->t[i].id);
		(*started)++;
		pthread_mutex_lock(&w->mtx);
		while (w->ndone == 0)
			pthread_cond_wait(&w->done, &w->mtx);
		st = w->t[i].st;
		if (st)
			sgi_err_relay(st, w->t[i].msg);
		pthread_mutex_unlock(&w->mtx);
	}
	return st;
}

sg_status sg_wall_create(sg_scene *s, const sg_wall_config *cfg, sg_wall **out)
{
	struct sg_wall *w;
	sg_status st;
	int i, started;
	if (!s || !cfg || !out)
		return sgi_err(SG_EINVAL, "sg_wall_create: NULL argument");
	if ((st = check_wall_config(cfg)))
		return st;
	if (!(w = wall_alloc(s, cfg)))
		return sgi_err(SG_ENOMEM, "sg_wall_create: no memory or no pin for the wall");
	st = open_tiles(w, &started);
	if (cfg->cluster) {
		sg_status bs = hooks(w)->barrier(cfg->cluster, "sg_wall_create");
		if (!st)
			st = bs;
	}
	if (st) {
		stop_tiles(w, started);
		sgi_pin_release(s, w->pin);
		pthread_mutex_destroy(&w->mtx);
		pthread_cond_destroy(&w->go);
		pthread_cond_destroy(&w->done);
		for (i = 0; i < w->n * w->sets; i++)
			sg_image_free(&w->imgs[i]);
		wall_free(w);
		return st;
	}
	w->st.tiles = cfg->cols * cfg->rows;
	w->st.local_tiles = w->n;
	if (cfg->cluster) {
		cfg->cluster->walls++;
		cfg->cluster->pipelined += cfg->latency > 0;
	}
	*out = w;
	return SG_OK;
}

static sg_status finish(struct sg_wall *w, uint64_t *swap_ns);

sg_status sg_wall_destroy(sg_wall *w)
{
	sg_status st = SG_OK, rs;
	int i;
	if (!w)
		return SG_OK;
	if (!pthread_equal(pthread_self(), w->owner))
		return sgi_err(SG_ETHREAD, "sg_wall_destroy: wall used from a thread other than its creator");
	if (w->cfg.cluster) {
		/* Collective: every rank completes what its last frames posted. */
		while (w->posted && !st)
			st = finish(w, NULL);
		rs = hooks(w)->frame_end(w->cfg.cluster);
		if (!st)
			st = rs;
		w->cfg.cluster->walls--;
		w->cfg.cluster->pipelined -= w->cfg.latency > 0;
	}
	stop_tiles(w, w->n);
	for (i = 0; i < w->n * w->sets; i++)
		sg_image_free(&w->imgs[i]);
	sgi_pin_release(w->s, w->pin);
	sg_image_free(&w->img);
	pthread_mutex_destroy(&w->mtx);
	pthread_cond_destroy(&w->go);
	pthread_cond_destroy(&w->done);
	sgi_free(w->t);
	sgi_free(w->imgs);
	sgi_free(w->ids);
	sgi_free(w->set_seq);
	sgi_free(w);
	return st;
}

static sg_status local_snapshot(struct sg_wall *w, uint64_t *snap)
{
	/* Inside a reader section, as reclaim.c requires of a new pin. */
	*snap = sgi_core_read_begin(w->s);
	sgi_pin_set(w->s, w->pin, *snap);
	sgi_core_read_end(w->s);
	return SG_OK;
}

static struct sgi_wall_geom geom(const struct sg_wall *w)
{
	struct sgi_wall_geom g = {w->cfg.cols, w->cfg.rows, w->cfg.tile_width, w->cfg.tile_height};
	return g;
}

/* The wall image, in this process. */
static sg_status assemble_local(struct sg_wall *w)
{
	struct sgi_wall_geom g = geom(w);
	sg_status st;
	int i;
	if (!w->img.rgba && (st = sg_image_alloc(&w->img, g.cols * g.tile_width, g.rows * g.tile_height)) != SG_OK)
		return st;
	for (i = 0; i < w->n; i++)
		if (w->imgs[i].rgba)
			sg_image_blit(&w->img, (w->ids[i] % g.cols) * g.tile_width, (w->ids[i] / g.cols) * g.tile_height,
			              &w->imgs[i]);
	w->have_img = 1;
	return SG_OK;
}

/* With a cluster: posts the swap barrier for the image set just drawn
 * (with the tiles, when gathering). */
static sg_status post(struct sg_wall *w)
{
	struct sgi_wall_geom g = geom(w);
	sg_status st = hooks(w)->gather_post(w->cfg.cluster, &g, &w->imgs[w->cur * w->n], w->ids, w->n,
	                                     w->cfg.gather);
	w->posted += st == SG_OK;
	return st;
}

/* Waits for the oldest posted swap (and gather): its set is `posted` sets
 * before the current one in the ring.  Rank 0 then has that frame's wall
 * image.  *swap_ns: the wait (may be NULL). */
static sg_status finish(struct sg_wall *w, uint64_t *swap_ns)
{
	struct sgi_wall_geom g = geom(w);
	int set = (w->cur - w->posted + w->sets) % w->sets;
	uint64_t ns = 0;
	sg_status st = SG_OK;
	sg_image *out = NULL;
	if (w->rank == 0 && w->cfg.gather) {
		if (!w->img.rgba)
			st = sg_image_alloc(&w->img, g.cols * g.tile_width, g.rows * g.tile_height);
		out = st ? NULL : &w->img;
	}
	w->posted--;
	{
		sg_status ws = hooks(w)->gather_wait(w->cfg.cluster, &g, &w->imgs[set * w->n], w->ids, w->n, out, &ns);
		if (!st)
			st = ws;
	}
	if (swap_ns)
		*swap_ns = ns;
	/* Every rank counts the same sets, so every rank reports the same
	 * seq: the snapshot the wall image of this set shows. */
	if (!st && w->set_seq[set]) {
		w->st.seq = w->set_seq[set];
		if (out)
			w->have_img = 1;
	}
	return st;
}

sg_status sg_wall_frame(sg_wall *w, sg_node root)
{
	uint64_t t0, t1, t2, t3, swap_ns = 0;
	sg_status st = SG_OK, rs, rs2;
	int i;
	if (!w)
		return sgi_err(SG_EINVAL, "sg_wall_frame: wall is NULL");
	if (!pthread_equal(pthread_self(), w->owner))
		return sgi_err(SG_ETHREAD, "sg_wall_frame: wall used from a thread other than its creator");
	if (sgi_self()->txn || sgi_self()->rdepth)
		return sgi_err(SG_ESTATE, "sg_wall_frame: inside a transaction or reader section");
	t0 = sgi_now_ns();
	st = w->cfg.cluster ? hooks(w)->frame_sync(w->cfg.cluster, w->s, w->pin, w->sets - 1, &w->snap)
	                    : local_snapshot(w, &w->snap);
	if (st) {
		sgi_pin_clear(w->s, w->pin); /* a failed agreement may have set it */
		return st;
	}
	t1 = sgi_now_ns();
	w->root = root;
	for (i = 0; i < w->n; i++)
		w->t[i].img = &w->imgs[w->cur * w->n + i];
	rs = run_tiles(w, CMD_FRAME);
	sgi_pin_clear(w->s, w->pin); /* every tile pinned S itself by now */
	t2 = sgi_now_ns();
	/* What the images just copied show: this snapshot, or in a latency
	 * mode the one before (none on the first frame). */
	if (!w->pipelined)
		w->set_seq[w->cur] = w->snap;
	else {
		w->set_seq[w->cur] = w->have_inflight ? w->inflight : 0;
		w->inflight = w->snap;
		w->have_inflight = 1;
	}
	/* The swap barrier and the gather run even after a tile failed, so no
	 * other rank waits for this one in vain.  Gathering, the barrier
	 * travels with the tiles (cluster_hooks.h).  With latency L this
	 * frame's is posted and frame N-L's waited for, so that ranks drew
	 * this frame before they wait for each other. */
	if (!w->cfg.cluster) {
		if (w->set_seq[0]) {
			w->st.seq = w->set_seq[0];
			st = w->cfg.gather ? assemble_local(w) : SG_OK;
		}
	} else if (w->sets > 1) {
		if (w->posted == w->sets - 1)
			st = finish(w, &swap_ns);
		rs2 = post(w);
		if (!st)
			st = rs2;
		w->cur = (w->cur + 1) % w->sets;
	} else if (!(st = post(w)))
		st = finish(w, &swap_ns);
	t3 = sgi_now_ns();
	w->st.frames++;
	w->st.sync_ns = t1 - t0;
	w->st.render_ns = t2 - t1;
	w->st.swap_ns = swap_ns;
	w->st.gather_ns = t3 - t2 - swap_ns;
	w->st.sync_ns_total += w->st.sync_ns;
	w->st.swap_ns_total += w->st.swap_ns;
	return rs ? rs : st;
}

sg_status sg_wall_flush(sg_wall *w)
{
	sg_status st = SG_OK;
	if (!w)
		return sgi_err(SG_EINVAL, "sg_wall_flush: wall is NULL");
	if (!pthread_equal(pthread_self(), w->owner))
		return sgi_err(SG_ETHREAD, "sg_wall_flush: wall used from a thread other than its creator");
	if (sgi_self()->txn || sgi_self()->rdepth)
		return sgi_err(SG_ESTATE, "sg_wall_flush: inside a transaction or reader section");
	/* A local wall in a latency mode: the frame still in the tiles'
	 * pipes is completed and becomes the wall image. */
	if (!w->cfg.cluster && w->pipelined && w->have_inflight) {
		w->have_inflight = 0;
		if ((st = run_tiles(w, CMD_FLUSH)) != SG_OK)
			return st;
		w->set_seq[0] = w->inflight;
		w->st.seq = w->inflight;
		return w->cfg.gather ? assemble_local(w) : SG_OK;
	}
	while (w->posted && !st)
		st = finish(w, NULL);
	return st;
}

sg_status sg_wall_read_image(sg_wall *w, sg_image *out)
{
	sg_status st;
	if (!w || !out)
		return sgi_err(SG_EINVAL, "sg_wall_read_image: NULL argument");
	if (!w->have_img)
		return sgi_err(SG_ENOENT, "sg_wall_read_image: no wall image here (before a frame, not rank 0, or no gather)");
	if ((st = sgi_image_fit(out, w->img.width, w->img.height)) != SG_OK)
		return st;
	memcpy(out->rgba, w->img.rgba, (size_t)w->img.width * w->img.height * 4);
	return SG_OK;
}

sg_status sg_wall_stats_get(sg_wall *w, sg_wall_stats *out)
{
	if (!w || !out)
		return sgi_err(SG_EINVAL, "sg_wall_stats_get: NULL argument");
	*out = w->st;
	return SG_OK;
}
