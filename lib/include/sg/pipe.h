/**
 * @file
 * sg/pipe.h — rendering pipes (paper 4.1, 5).
 *
 * A pipe is one GL context (OSMesa or EGL: sg_platform) with its colour
 * and depth buffers, its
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
 *     SG_MODE_SERIAL                one traversal that draws as it goes;
 *     SG_MODE_MULTISTAGE            view, then render, in the caller; no latency;
 *     SG_MODE_MULTISTAGE_PARALLEL   view and render in two pipe threads,
 *                                   concurrently, on multi-buffered draw
 *                                   lists; one frame of latency;
 *     SG_MODE_VIEW_PARALLEL         view in a pipe thread, render in the
 *                                   caller; one frame of latency.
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
 * Waiting, by backend.  mutex: a frame is one reader section from its
 * begin to its wait (the paper's policy, enforced), so a frame's begin
 * waits while another thread's transaction is open (or a writer waits),
 * and writers wait until the frame is done.  rcu and epoch: frames never
 * wait for writers and writers never wait for frames; each frame draws the
 * snapshot it took at its view stage.  A frame's begin and sg_pipe_flush
 * are refused inside the calling thread's transaction or reader section,
 * picking inside its transaction (SG_ESTATE), where on mutex they would
 * wait for themselves.
 *
 * Errors every pipe call may answer: SG_EINVAL (pipe NULL), SG_ETHREAD
 * (not the pipe's thread).  Each call lists the others.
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

/** A rendering pipe: one GL context (OSMesa or EGL) and its renderer (opaque). */
typedef struct sg_pipe sg_pipe;

/** Processing mode: which threads run a frame's stages (above). */
typedef enum sg_mode {
	SG_MODE_SERIAL = 0,          /**< one traversal that draws as it goes */
	SG_MODE_MULTISTAGE,          /**< view, then render, in the caller (the default) */
	SG_MODE_MULTISTAGE_PARALLEL, /**< view and render in two pipe threads; latency 1 */
	SG_MODE_VIEW_PARALLEL,       /**< view in a pipe thread, render in the caller; latency 1 */
	SG_MODE_COUNT                /**< the number of modes; not a mode */
} sg_mode;

/** Stereo: how the camera's two eyes are drawn. */
typedef enum sg_stereo {
	SG_STEREO_MONO = 0, /**< one eye, no stereo */
	SG_STEREO_ANAGLYPH, /**< red (left eye) / blue-green (right) into one image */
	SG_STEREO_PAIR,     /**< left and right eyes into two images */
} sg_stereo;

/** How the context cache retains primitives in GL. */
typedef enum sg_retained {
	SG_RETAINED_DISPLAY_LISTS = 0, /**< the default, as in the paper */
	SG_RETAINED_BUFFERS,           /**< vertex/index buffer objects */
} sg_retained;

/**
 * Where a pipe's GL context comes from.  Every platform draws the same
 * images through the same render stage (a compatibility-profile context:
 * display lists and buffer objects work on each); an EGL pipe draws into a
 * framebuffer object of its tile's size and reads it back.
 *
 * The environment variable SG_PLATFORM, when set, overrides the
 * configuration's choice for every pipe of the run: "osmesa", "egl"
 * (surfaceless), "egl-device" (the first hardware device, else the
 * software one), "egl-device:N" (device N) or "auto".
 */
typedef enum sg_platform {
	SG_PLATFORM_AUTO = 0,        /**< a hardware EGL device, else EGL on llvmpipe, else OSMesa */
	SG_PLATFORM_OSMESA,          /**< OSMesa (SG_EGL if the build has none: -DSG_OSMESA=OFF) */
	SG_PLATFORM_EGL_SURFACELESS, /**< EGL_MESA_platform_surfaceless, no display */
	SG_PLATFORM_EGL_DEVICE,      /**< EGL_EXT_platform_device: sg_pipe_config.device */
	SG_PLATFORM_COUNT            /**< the number of platforms; not a platform */
} sg_platform;

/** A pipe's configuration (sg_pipe_config_default gives the defaults). */
typedef struct sg_pipe_config {
	int width;                         /**< this pipe's image (the tile): pixels across, 1..8192 */
	int height;                        /**< ... and down, 1..8192 */
	int display_width;                 /**< the virtual display; 0: the tile's */
	int display_height;                /**< the virtual display; 0: the tile's */
	int tile_x;                        /**< tile's top-left pixel in the display: column */
	int tile_y;                        /**< ... and row */
	sg_mode mode;                      /**< processing mode (default SG_MODE_MULTISTAGE) */
	uint32_t passes;                   /**< SG_PASS_* enabled (default all) */
	sg_stereo stereo;                  /**< default SG_STEREO_MONO */
	sg_retained retained;              /**< default SG_RETAINED_DISPLAY_LISTS */
	float clear[4];                    /**< background unless the scene sets one (default opaque black) */
	int delete_budget;                 /**< GL deletions per frame (default 256) */
	sg_platform platform;              /**< default SG_PLATFORM_AUTO (SG_PLATFORM overrides) */
	int device;                        /**< SG_PLATFORM_EGL_DEVICE: index in EGL's device list, or -1
	                                      (the default): the first hardware device, else the
	                                      software one.  An index beyond the list: SG_EGL,
	                                      nothing created */
	int keep_malloc;                   /**< nonzero: leave the process's malloc settings alone (see
	                                      "Memory" above; default 0: the first pipe sets the trim
	                                      threshold) */
} sg_pipe_config;

/** Fills `cfg` with the defaults above for a width x height image (NULL:
 * does nothing). */
void sg_pipe_config_default(sg_pipe_config *cfg, int width, int height);

/**
 * Creates a pipe on scene `s` into `*out`: its GL context, and the stage
 * threads its mode needs.  Any thread; that thread owns the pipe.  Never
 * waits for writers.
 *
 * Errors: SG_EINVAL (a NULL argument; a size outside 1..8192; a tile not
 * inside the display; a bad mode, stereo, retained, passes or
 * delete_budget, platform), SG_EGL (the platform fails or this build lacks
 * it, an EGL device index beyond the list, or GALLIUM_DRIVER names a driver
 * other than llvmpipe or softpipe), SG_ENOMEM (no memory or no thread).
 */
sg_status sg_pipe_create(sg_scene *s, const sg_pipe_config *cfg, sg_pipe **out);
/** Completes frames in flight, deletes every GL object, the context and the
 * pipe's threads.  NULL is accepted.  The pipe's thread only. */
sg_status sg_pipe_destroy(sg_pipe *p);

/**
 * Renders a frame of the graph below `root` (blocking, like rmFrame):
 * sg_pipe_frame_begin, then sg_pipe_wait.  In the latency modes the image
 * it completes is the previous frame's.
 *
 * Errors: those of the two calls.
 */
sg_status sg_pipe_frame(sg_pipe *p, sg_node root);
/** Non-blocking form: starts the frame and returns; sg_pipe_wait completes
 * it.  In the modes without stage threads it does all the work itself.
 * Errors: SG_ESTATE (a begun frame not waited for, or inside the caller's
 * transaction or reader section). */
sg_status sg_pipe_frame_begin(sg_pipe *p, sg_node root);
/** Waits for the frame begun by sg_pipe_frame_begin and answers its
 * status: SG_ESTALE (root is not a live node), SG_ENOMEM (draw list
 * incomplete).  Errors: SG_ESTATE (no frame begun). */
sg_status sg_pipe_wait(sg_pipe *p);
/** Completes the frame still in flight in the latency modes (no-op
 * otherwise), so that sg_pipe_read_image gives the last frame drawn.
 * Errors: SG_ESTATE (a begun frame not waited for, or inside the caller's
 * transaction or reader section). */
sg_status sg_pipe_flush(sg_pipe *p);

/**
 * Copies the last completed image (eye 0: mono, anaglyph or left; eye 1:
 * right, SG_STEREO_PAIR only) into `out` (free with sg_image_free).  Rows
 * top-down.  Never waits for writers.
 *
 * `out` is empty (zeroed), then allocated by the call, or an image an
 * earlier call (or sg_image_alloc) made: one of the pipe's size is reused,
 * one of another size freed and replaced.  Reading every frame into one
 * image so costs a copy, not an allocation: a fresh image of a frame's
 * size is new pages that the copy faults in (about 4 ms for 800x600 on
 * the machines of docs/bench, against 0.2 for the copy alone).
 *
 * Errors: SG_EINVAL (out NULL, or an eye not drawn), SG_ENOENT (before the
 * first image; out unchanged), SG_ENOMEM (out left empty).
 */
sg_status sg_pipe_read_image(sg_pipe *p, int eye, sg_image *out);

/**
 * Picking (as OpenRM's rmFramePick): the primitives under pixel (x, y) of
 * this pipe's image (row 0 at the top), for the graph below `root` as the
 * pipe's next frame would draw it — same camera, tile, masks, culling,
 * switch and LOD choices (mono, or the left eye).  It reads one snapshot,
 * inside a reader section, so it sees the same consistent version a frame
 * does and never blocks writers on the rcu and epoch backends (on mutex it
 * waits for an open transaction, as a getter does).  Triangles, strips,
 * indexed triangles and quads are hit; points and lines are not.
 * Call from the pipe's thread, not between a frame's begin and its wait.
 */
typedef struct sg_pick_hit {
	sg_node node;       /**< the node holding the primitive */
	sg_prim prim;       /**< the primitive hit */
	uint32_t triangle;  /**< index of the triangle within the primitive */
	float depth;        /**< window depth, 0 near .. 1 far, as GL's depth buffer */
	float distance;     /**< from the ray's start on the near plane, camera units */
	float point[3];     /**< hit point in the camera node's frame ("world") */
} sg_pick_hit;

/** The nearest hit under pixel (x, y) into `*hit`.
 * Errors: SG_EINVAL (hit NULL, or the pixel outside the image), SG_ENOENT
 * (the ray hits nothing), SG_ESTALE (root is not a live node), SG_ESTATE
 * (a begun frame not waited for, or inside the caller's transaction),
 * SG_ENOMEM. */
sg_status sg_pipe_pick(sg_pipe *p, sg_node root, int x, int y, sg_pick_hit *hit);
/** Every hit along the ray, nearest first: up to cap in out, all in
 * *count (0 when nothing is hit, which is not an error).
 * Errors: as sg_pipe_pick's, but for SG_ENOENT; SG_EINVAL also for count
 * NULL or out NULL with cap > 0. */
sg_status sg_pipe_pick_all(sg_pipe *p, sg_node root, int x, int y, sg_pick_hit *out, size_t cap, size_t *count);

/** A pipe's counters (sg_pipe_stats_get). */
typedef struct sg_pipe_stats {
	uint64_t frames;        /**< frames whose render stage completed */
	uint64_t cache_hits;    /**< draws that found a current retained object */
	uint64_t rebuilds;      /**< retained objects (re)built from a new key */
	uint64_t deletions;     /**< retained objects deleted */
	uint64_t gl_alive;      /**< retained GL objects alive in this context */
	uint64_t draws;         /**< primitives drawn in the last frame */
	uint64_t culled;        /**< subtrees culled in the last frame */
	uint64_t dl_entries;    /**< draw-list entries of the last frame */
	uint64_t view_ns;       /**< last frame's view stage */
	uint64_t render_ns;     /**< last frame's render stage (glFinish included) */
	uint64_t seq;           /**< snapshot the last completed frame drew */
	uint64_t errors;        /**< primitives skipped as malformed or out of memory */
} sg_pipe_stats;

/** Copies the pipe's counters into `*out`.  Any thread (the one pipe call
 * that is not the owner's), at any time; waits only for the pipe's own
 * short stats lock, never for writers or frames.
 * Errors: SG_EINVAL (a NULL argument). */
sg_status sg_pipe_stats_get(sg_pipe *p, sg_pipe_stats *out);

/** The platform the pipe renders on, as chosen (never SG_PLATFORM_AUTO). */
sg_platform sg_pipe_platform(const sg_pipe *p);
/** "osmesa", "egl", "egl-device" or "auto"; "?" for a value out of range. */
const char *sg_platform_name(sg_platform pl);

#ifdef __cplusplus
}
#endif
#endif
