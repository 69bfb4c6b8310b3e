/*
 * render.h — the renderer's internals: the pipe, the context cache, the
 * render stage.  Draw lists are in dlist.h, the view stage and its sink in
 * view.h.
 *
 * Who calls whom (no circle): pipe.c runs frames: view.c (through a sink)
 * and stage.c; stage.c executes lists and uses ctx_cache.c; pick.c and
 * stage.c plug their sinks into view.c; view.c calls only dlist.h's emit
 * calls and the sink's hooks.
 */
#ifndef SGI_RENDER_H
#define SGI_RENDER_H

#include <pthread.h>

#include <time.h>

#include "dlist.h"
#include "internal.h"
#include "malloc_tune.h"
#include "sg/pipe.h"
#include "view.h"

struct sgi_plat;
struct sgi_gl;

/* Context cache (paper 4.1): per pipe, indexed by slot. */
struct sgi_cache_prim {
	uint64_t key;     /* 0: empty */
	uint32_t gen;
	uint32_t list;    /* display list name */
	uint32_t buf[SG_ATTR_COUNT]; /* buffer objects */
	uint32_t count;   /* vertices or indices to draw */
	uint8_t has[SG_ATTR_COUNT];
	uint8_t mode;     /* sg_retained it was built with */
};
struct sgi_cache_tex {
	uint64_t key_id, key_data; /* key_id 0: empty */
	uint32_t gen;
	uint32_t name;
};

struct sgi_delq_item { uint8_t kind; uint32_t idx, gen; };

struct sgi_stage_thread {
	pthread_t th;
	int started;
	int busy;            /* a job is posted or running */
	int stop;
	void (*job)(struct sg_pipe *, void *);
	void *arg;
	pthread_mutex_t mtx;
	pthread_cond_t cond;
};

struct sg_pipe {
	sg_scene *s;
	sg_pipe_config cfg;
	pthread_t owner;
	struct sgi_plat *plat;      /* the GL context (platform.h) */
	const struct sgi_gl *glf;   /* its entry points (gl_fns.h) */
	sg_platform platform;      /* as chosen (sg_pipe_platform) */
	int device;                /* EGL device asked for, resolved */
	unsigned char *buf;        /* the next image's buffer, rows top-down */
	struct sgi_dlist dl[2];     /* multi-buffered */
	int cur;                   /* list the next view stage fills */
	int pending_render;        /* a list waiting for its render stage (latency modes) */
	int in_frame;              /* a begin without its wait */
	int frame_locked;          /* the caller holds an exclusive frame section */
	uint64_t frame_snap;       /* its snapshot */
	sg_node root;
	struct sgi_stage_thread viewer, renderer; /* pipe threads, by mode */
	sg_status frame_status;

	/* render-stage state: touched only by the thread that owns the context */
	struct sgi_cache_prim *pc; uint32_t npc;
	struct sgi_cache_tex *tc; uint32_t ntc;
	uint32_t max_name;         /* highest GL name the cache generated */
	struct {                   /* what GL has now, to skip redundant calls */
		const sg_props *props;
		sg_props cur;
		int valid, color_dirty, normalize;
		int color_material, texture;
		uint32_t tex_name;
	} gl;
	struct {                   /* the list's SGI_OP_LEAF_BASE and _PRIM now (dlist.h) */
		uint32_t mat, props, slot;
		uint32_t loaded;   /* the base GL's modelview is, UINT32_MAX if another */
		const struct sgi_prim_ver *pv;
		const struct sgi_tex_ver *tex;
	} leaf;

	pthread_mutex_t delq_mtx;  /* the reclaimer pushes, the render stage pops */
	struct sgi_delq_item *delq; uint32_t ndelq, capdelq;

	pthread_mutex_t img_mtx;   /* last completed images */
	sg_image img[2];
	int have_img;

	sg_pipe_stats rstats;      /* counted by the context's thread alone */
	pthread_mutex_t stats_mtx;
	sg_pipe_stats stats;       /* published copy, under stats_mtx */
	uint64_t frame_no;
	uint64_t want_snap;        /* the next frame's snapshot, from a wall */
};

/* Render-stage counters: touched by the context's thread alone and
 * published under stats_mtx once per frame (pipe.c). */
#define sgi_stat_add(p, field, n) ((p)->rstats.field += (uint64_t)(int64_t)(n))

static inline uint64_t sgi_now_ns(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

/* pick.c: the picker, a view sink. */
struct sgi_pick {
	struct sgi_view_sink sink;
	int x, y;                 /* pixel, row 0 at the top */
	const struct sg_pipe *p;
	float pv[16];             /* the camera of the ray below */
	float ray_o[3], ray_d[3]; /* the pixel's ray, camera frame */
	int have_ray;
	sg_pick_hit *hits;
	size_t n, cap;
	int oom;
};

/* stage.c: the render stage, with the pipe's context current. */
sg_status sgi_gl_init(struct sg_pipe *p);
/* Draws channel ch of d: clear, opaque, transparent and 2D passes. */
void sgi_render_channel(struct sg_pipe *p, struct sgi_dlist *d, int ch);
/* glFinish, then makes the buffer the pipe's image of `eye`. */
void sgi_publish_image(struct sg_pipe *p, int eye);
/* The serial executor: a view sink drawing as the traversal emits. */
struct sgi_serial_sink {
	struct sgi_view_sink sink;
	struct sg_pipe *p;
};
void sgi_serial_sink_init(struct sgi_serial_sink *k, struct sg_pipe *p);

/* ctx_cache.c: the context cache, with the pipe's context current. */
/* Primitive slot's GL object, rebuilt if stale against pv's key (paper
 * 4.3); NULL if it cannot be built (counted as an error). */
struct sgi_cache_prim *sgi_cache_prim_get(struct sg_pipe *p, uint32_t slot, const struct sgi_prim_ver *pv);
/* Draws it (the list, or the buffers as client arrays). */
void sgi_cache_prim_call(struct sg_pipe *p, const struct sgi_cache_prim *c, const struct sgi_prim_ver *pv);
/* Binds tv (texture slot `slot`), uploading what is stale; NULL: texturing off. */
void sgi_cache_tex_bind(struct sg_pipe *p, const struct sgi_tex_ver *tv, uint32_t slot);
void sgi_gl_delete_all(struct sg_pipe *p);
/* Lists, buffers and textures alive among the names the cache generated
 * (glIs*): gl_alive of the stats while rendering, zero after delete_all. */
uint32_t sgi_gl_names_alive(struct sg_pipe *p);
/* Deletes GL objects of destroyed slots, at most delete_budget of them. */
void sgi_exec_drain(struct sg_pipe *p);

/* pipe.c */
void sgi_make_current(struct sg_pipe *p);
/* Frames a snapshot the caller keeps pinned until this returns (wall.c). */
sg_status sgi_pipe_frame_at(struct sg_pipe *p, sg_node root, uint64_t snap);

#endif
