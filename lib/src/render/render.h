/*
 * render.h — the renderer's internals: draw lists, the context cache, the
 * pipe.
 *
 * Draw lists (paper 5) are what the view stage hands the render stage:
 * opcode/value/data entries.  Transforms and small state are copied into
 * the list, its arenas or the entries themselves (a translated leaf's
 * column, a node's packed properties): frame accurate by construction.
 * Heavy payload is a pointer to an immutable primitive version, kept alive
 * by the list's pin until the render stage is done with it.  A list's size
 * is bounded by the scene's: at most a few entries per node and primitive
 * visited.
 */
#ifndef SG_RENDER_H
#define SG_RENDER_H

#include <pthread.h>

#include "internal.h"
#include "malloc_tune.h"
#include "sg/pipe.h"

struct sg_plat;
struct sg_gl;

enum sg_op {
	OP_MATRIX = 0,  /* value: matrix index (modelview); aux non-NULL: it scales */
	OP_PROPS,       /* value: props index (effective render properties) */
	OP_DRAW,        /* data: prim version, aux: texture version or NULL, value: prim slot */
	OP_LIGHTS,      /* value: matrix index the lights are in; data: params */
	OP_LIGHTS_OFF,  /* back to the default light */
	OP_FOG,         /* data: params (NULL: fog off) */
	OP_CLIP,        /* value: matrix index; data: params (NULL: all off) */
	OP_CALLBACK,    /* data: node version; value: node slot; aux: NULL pre, else post */
	OP_PROJECTION,  /* value: matrix index (projection) */
	OP_XLATE,       /* value: matrix index, | SG_DL_SCALES if it scales; col: the
	                   modelview is that matrix with this last column (a
	                   translated leaf: a quarter of a matrix in the list) */
	OP_PROPS_SET,   /* value: props index; pack on: a node's props over it, as
	                   sg_props_pack packed them, running on into as many
	                   entries as they need (SG_DL_PROPS_ENTRIES) */
};
#define SG_DL_SCALES 0x80000000u /* matrix indices stay below it (add_matrix) */

struct sg_dl_entry {
	uint32_t op;
	uint32_t value;
	union {
		struct { const void *data, *aux; };
		float col[4]; /* OP_XLATE */
		unsigned char pack[16]; /* OP_PROPS_SET */
	};
};
/* OP_PROPS_SET: the entries, the first included, that len packed bytes take. */
#define SG_DL_PROPS_ENTRIES(len) \
	(((len) + sizeof(struct sg_dl_entry) - sizeof(((struct sg_dl_entry *)0)->pack) - 1) / sizeof(struct sg_dl_entry) + 1)
#define SG_DL_PROPS_MAX 5
_Static_assert(16 + (SG_DL_PROPS_MAX - 1) * 24 == SG_PROPS_PACKED_BYTES && sizeof(struct sg_dl_entry) == 24,
               "a packing's whole-entry copy stays inside it");

/* A transparent draw, sorted back to front by its eye-space depth. */
struct sg_dl_sorted {
	float depth;
	uint32_t matrix, props, slot;
	const struct sg_prim_ver *prim;
	const struct sg_tex_ver *tex;
	const struct sg_params *lights; /* lights in effect there (NULL: default) */
	uint32_t lights_mat;
	int normalize;                  /* the modelview scales */
};

struct sg_dl_vec { struct sg_dl_entry *e; uint32_t n, cap; };

/* One pass list set for one stereo channel. */
struct sg_dl_chan {
	struct sg_dl_vec opaque, overlay;
	struct sg_dl_sorted *trans;
	uint32_t ntrans, captrans;
	uint32_t proj;        /* matrix index of the 3D projection */
	uint32_t proj2d;      /* matrix index of the 2D projection */
};

struct sg_dlist {
	struct sg_dl_chan ch[2]; /* mono/left, right */
	int nchan;
	float (*mat)[16]; uint32_t nmat, capmat;
	sg_props *props; uint32_t nprops, capprops;
	float clear[4];
	uint64_t seq;         /* snapshot drawn */
	uint64_t want;        /* nonzero: draw this snapshot (a wall's, pinned by it) */
	int pin;              /* keeps what this list references alive */
	uint64_t draws, culled, errors;
	uint64_t view_ns;
	sg_status status;     /* SG_ENOMEM if something could not be listed */
	uint64_t frame;
};

/* Context cache (paper 4.1): per pipe, indexed by slot. */
struct sg_cache_prim {
	uint64_t key;     /* 0: empty */
	uint32_t gen;
	uint32_t list;    /* display list name */
	uint32_t buf[SG_ATTR_COUNT]; /* buffer objects */
	uint32_t count;   /* vertices or indices to draw */
	uint8_t has[SG_ATTR_COUNT];
	uint8_t mode;     /* sg_retained it was built with */
};
struct sg_cache_tex {
	uint64_t key_id, key_data; /* key_id 0: empty */
	uint32_t gen;
	uint32_t name;
};

struct sg_delq_item { uint8_t kind; uint32_t idx, gen; };

struct sg_stage_thread {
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
	struct sg_plat *plat;      /* the GL context (platform.h) */
	const struct sg_gl *glf;   /* its entry points (gl_fns.h) */
	sg_platform platform;      /* as chosen (sg_pipe_platform) */
	int device;                /* EGL device asked for, resolved */
	unsigned char *buf;        /* the next image's buffer, rows top-down */
	struct sg_dlist dl[2];     /* multi-buffered */
	int cur;                   /* list the next view stage fills */
	int pending_render;        /* a list waiting for its render stage (latency modes) */
	int in_frame;              /* a begin without its wait */
	int frame_locked;          /* the caller holds an exclusive frame section */
	uint64_t frame_snap;       /* its snapshot */
	sg_node root;
	struct sg_stage_thread viewer, renderer; /* pipe threads, by mode */
	sg_status frame_status;

	/* render-stage state: touched only by the thread that owns the context */
	struct sg_cache_prim *pc; uint32_t npc;
	struct sg_cache_tex *tc; uint32_t ntc;
	uint32_t max_name;         /* highest GL name the cache generated */
	struct {                   /* what GL has now, to skip redundant calls */
		const sg_props *props;
		sg_props cur;
		int valid, color_dirty, normalize;
		int color_material, texture;
		uint32_t tex_name;
	} gl;

	pthread_mutex_t delq_mtx;  /* the reclaimer pushes, the render stage pops */
	struct sg_delq_item *delq; uint32_t ndelq, capdelq;

	pthread_mutex_t img_mtx;   /* last completed images */
	sg_image img[2];
	int have_img;

	sg_pipe_stats rstats;      /* counted by the context's thread alone */
	pthread_mutex_t stats_mtx;
	sg_pipe_stats stats;       /* published copy, under stats_mtx */
	uint64_t frame_no;
	uint64_t want_snap;        /* the next frame's snapshot, from a wall */
};

/* view.c */
void sg_dlist_reset(struct sg_dlist *d);
void sg_dlist_free(struct sg_dlist *d);
/* Fills d from the graph below root at the snapshot the call takes; holds
 * the reader section only while traversing, and sets d's pin. */
void sg_view_stage(struct sg_pipe *p, struct sg_dlist *d, sg_node root);
/* Serial mode: the same traversal drawing as it goes (context current). */
void sg_view_stage_ex(struct sg_pipe *p, struct sg_dlist *d, sg_node root, int immediate);

/* pick.c: the ray and the hits of a pick traversal. */
struct sg_pick {
	int x, y;                 /* pixel, row 0 at the top */
	sg_pick_hit *hits;
	size_t n, cap;
	int oom;
};
/* Called by the view traversal for each primitive it would draw. */
void sg_pick_prim(struct sg_pick *pk, const float ray_o[3], const float ray_d[3], const float model[16],
                  const float proj_view[16], uint32_t node_slot, uint32_t node_gen, uint32_t prim_slot,
                  const struct sg_prim_ver *pv);
/* The view stage's traversal, picking instead of emitting (view.c). */
void sg_view_pick(struct sg_pipe *p, sg_node root, struct sg_pick *pk, sg_status *st);

/* exec.c: with the pipe's context current. */
sg_status sg_gl_init(struct sg_pipe *p);
void sg_gl_fini(struct sg_pipe *p);
void sg_render_channel(struct sg_pipe *p, struct sg_dlist *d, int ch);
/* Executes the entry at e; returns how many entries it took (OP_PROPS_SET
 * may take several). */
uint32_t sg_exec_entry(struct sg_pipe *p, struct sg_dlist *d, const struct sg_dl_entry *e);
void sg_exec_begin_channel(struct sg_pipe *p, struct sg_dlist *d, int ch);
/* Draws channel ch's transparent and 2D lists (the serial mode's tail). */
void sg_render_rest(struct sg_pipe *p, struct sg_dlist *d, int ch);
void sg_gl_delete_all(struct sg_pipe *p);
/* Lists, buffers and textures alive among the names the cache generated
 * (glIs*): gl_alive of the stats while rendering, zero after delete_all. */
uint32_t sg_gl_names_alive(struct sg_pipe *p);
/* Deletes GL objects of destroyed slots, at most delete_budget of them. */
void sg_exec_drain(struct sg_pipe *p);

/* pipe.c */
uint64_t sg_now_ns(void);
/* glFinish, then copies the buffer into the pipe's image of `eye`. */
void sg_publish_image(struct sg_pipe *p, int eye);
void sg_make_current(struct sg_pipe *p);
/* Frames a snapshot the caller keeps pinned until this returns (wall.c). */
sg_status sg_pipe_frame_at(struct sg_pipe *p, sg_node root, uint64_t snap);
/* sg_pipe_read_image of eye 0 into dst's buffer, kept from frame to frame
 * (allocated when dst has none of the pipe's size). */
sg_status sg_pipe_copy_image(struct sg_pipe *p, sg_image *dst);

#endif
