/*
 * sg/pipe.h — rendering pipes (paper 4.1, 5).
 *
 * A pipe is one OSMesa context with its colour and depth buffers, its
 * context cache (retained GL objects of the scene's primitives and
 * textures, keyed by context cache keys) and its multistage renderer: a
 * view stage that traverses the scene and emits compact draw lists, and a
 * render stage that executes them.  Several pipes render one scene at the
 * same time from their own threads, while writers write.
 *
 * Threads.  A pipe belongs to the thread that created it: every call but
 * sg_pipe_stats_get must come from that thread (SG_ETHREAD otherwise; GL
 * contexts are not to be shared between threads).  Depending on the mode
 * the pipe runs stages in threads of its own:
 *
 *   SG_MODE_SERIAL                one traversal that draws as it goes;
 *   SG_MODE_MULTISTAGE            view, then render, in the caller; no latency;
 *   SG_MODE_MULTISTAGE_PARALLEL   view and render in two pipe threads,
 *                                 concurrently, on multi-buffered draw
 *                                 lists; one frame of latency;
 *   SG_MODE_VIEW_PARALLEL         view in a pipe thread, render in the
 *                                 caller; one frame of latency.
 *
 * With one frame of latency, the image completed by frame N's call is
 * frame N-1's; sg_pipe_flush completes the frame still in flight.
 *
 * Tiles.  A pipe may draw one tile of a larger virtual display: its
 * camera's frustum is that of the whole display, cut to the tile (an
 * off-centre sub-frustum), so that the tiles of a wall compose into the
 * image one pipe of the display's size would draw.
 *
 * Frames are frame accurate: each frame draws one snapshot of the scene,
 * and everything it draws stays alive until its render stage is done.
 *
 * Memory: the one thing the library does to the process.  The first
 * sg_pipe_create (of any scene, any thread) whose config does not set
 * keep_malloc sets glibc's malloc trim threshold to 64 MiB
 * (mallopt(M_TRIM_THRESHOLD)), once, for the whole process.  llvmpipe
 * allocates and frees its scratch buffers every frame; with glibc's small
 * dynamic default the heap gives them back to the kernel at every free and
 * the next frame page-faults them in again (measured: about 2700 faults a
 * frame instead of a few tens, and frames up to 3-4x slower where faults
 * are dear: docs/renderer.md).  Costs: each malloc arena may keep up to
 * 64 MiB of freed memory instead of returning it (measured: the peak
 * resident set of the benchmark scene's program grows 0.5-4 MB), and, as
 * with any fixed threshold, glibc stops raising its mmap threshold, so
 * allocations of 128 KiB and more stay mmap'ed.  It is not done when the
 * environment sets SG_MALLOC_TUNE=0, or when GLIBC_TUNABLES already names
 * a glibc.malloc tunable (the user's own choice stands).  A program that
 * calls mallopt itself and wants its values kept calls it after its first
 * pipe, or sets keep_malloc in every pipe's config.
 */
#ifndef SG_PIPE_H
#define SG_PIPE_H

#include "sg/image.h"
#include "sg/node.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sg_pipe sg_pipe;

typedef enum sg_mode {
	SG_MODE_SERIAL = 0,
	SG_MODE_MULTISTAGE,
	SG_MODE_MULTISTAGE_PARALLEL,
	SG_MODE_VIEW_PARALLEL,
	SG_MODE_COUNT
} sg_mode;

typedef enum sg_stereo {
	SG_STEREO_MONO = 0,
	SG_STEREO_ANAGLYPH, /* red (left eye) / blue-green (right) into one image */
	SG_STEREO_PAIR,     /* left and right eyes into two images */
} sg_stereo;

typedef enum sg_retained {
	SG_RETAINED_DISPLAY_LISTS = 0, /* the default, as in the paper */
	SG_RETAINED_BUFFERS,           /* vertex/index buffer objects */
} sg_retained;

typedef struct sg_pipe_config {
	int width, height;                 /* this pipe's image (the tile) */
	int display_width, display_height; /* the virtual display; 0: the tile's */
	int tile_x, tile_y;                /* tile's top-left pixel in the display */
	sg_mode mode;
	uint32_t passes;                   /* SG_PASS_* enabled (default all) */
	sg_stereo stereo;
	sg_retained retained;
	float clear[4];                    /* background unless the scene sets one */
	int delete_budget;                 /* GL deletions per frame (default 256) */
	/** Nonzero: leave the process's malloc settings alone (see "Memory"
	 * above; default 0: the first pipe sets the trim threshold). */
	int keep_malloc;
} sg_pipe_config;

void sg_pipe_config_default(sg_pipe_config *cfg, int width, int height);

sg_status sg_pipe_create(sg_scene *s, const sg_pipe_config *cfg, sg_pipe **out);
/* Completes frames in flight, deletes every GL object, the context and the
 * pipe's threads.  NULL is accepted. */
sg_status sg_pipe_destroy(sg_pipe *p);

/* Renders a frame of the graph below `root` (blocking, like rmFrame). */
sg_status sg_pipe_frame(sg_pipe *p, sg_node root);
/* Non-blocking form: starts the frame and returns; sg_pipe_wait completes
 * it.  A second begin before the wait answers SG_ESTATE. */
sg_status sg_pipe_frame_begin(sg_pipe *p, sg_node root);
sg_status sg_pipe_wait(sg_pipe *p);
/* Completes the frame still in flight in the latency modes (no-op otherwise). */
sg_status sg_pipe_flush(sg_pipe *p);

/*
 * Copies the last completed image (eye 0: mono, anaglyph or left; eye 1:
 * right, SG_STEREO_PAIR only) into `out`, allocated by the call (free with
 * sg_image_free).  Rows top-down.  SG_ENOENT before the first image.
 */
sg_status sg_pipe_read_image(sg_pipe *p, int eye, sg_image *out);

/*
 * Picking (as OpenRM's rmFramePick): the primitives under pixel (x, y) of
 * this pipe's image (row 0 at the top), for the graph below `root` as the
 * pipe's next frame would draw it — same camera, tile, masks, culling,
 * switch and LOD choices (mono, or the left eye).  It reads one snapshot,
 * inside a reader section, so it sees the same consistent version a frame
 * does and never blocks writers on the rcu backend.  Triangles, strips,
 * indexed triangles and quads are hit; points and lines are not.
 * Call from the pipe's thread, not between a frame's begin and its wait.
 */
typedef struct sg_pick_hit {
	sg_node node;       /* the node holding the primitive */
	sg_prim prim;
	uint32_t triangle;  /* index of the triangle within the primitive */
	float depth;        /* window depth, 0 near .. 1 far, as GL's depth buffer */
	float distance;     /* from the ray's start on the near plane, camera units */
	float point[3];     /* hit point in the camera node's frame ("world") */
} sg_pick_hit;

/* The nearest hit; SG_ENOENT if the ray hits nothing. */
sg_status sg_pipe_pick(sg_pipe *p, sg_node root, int x, int y, sg_pick_hit *hit);
/* Every hit along the ray, nearest first: up to cap in out, all in *count. */
sg_status sg_pipe_pick_all(sg_pipe *p, sg_node root, int x, int y, sg_pick_hit *out, size_t cap, size_t *count);

typedef struct sg_pipe_stats {
	uint64_t frames;        /* frames whose render stage completed */
	uint64_t cache_hits;    /* draws that found a current retained object */
	uint64_t rebuilds;      /* retained objects (re)built from a new key */
	uint64_t deletions;     /* retained objects deleted */
	uint64_t gl_alive;      /* retained GL objects alive in this context */
	uint64_t draws;         /* primitives drawn in the last frame */
	uint64_t culled;        /* subtrees culled in the last frame */
	uint64_t dl_entries;    /* draw-list entries of the last frame */
	uint64_t view_ns;       /* last frame's view stage */
	uint64_t render_ns;     /* last frame's render stage (glFinish included) */
	uint64_t seq;           /* snapshot the last completed frame drew */
	uint64_t errors;        /* primitives skipped as malformed or out of memory */
} sg_pipe_stats;

sg_status sg_pipe_stats_get(sg_pipe *p, sg_pipe_stats *out);

#ifdef __cplusplus
}
#endif
#endif
