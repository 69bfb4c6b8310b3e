/**
 * @file
 * sg/wall.h — a tiled display: one pipe per tile, all tiles in one frame.
 *
 * A wall of cols x rows tiles renders the graph below a root as one virtual
 * display; each tile is a pipe (sg/pipe.h) drawing its off-centre part of
 * the display's frustum.  Every tile of a frame draws the same snapshot of
 * the scene — frame accuracy across the wall, not just within a pipe — and
 * sg_wall_frame returns when every tile has finished (the swap barrier).
 *
 * Where the tiles run is configuration, not code:
 *     cluster == NULL   each tile's pipe is a thread of this process;
 *     cluster != NULL   the tiles are spread over the cluster's ranks (tile t
 *                       on rank t % ranks), each rank driving its own as
 *                       threads, on its replica of the scene (sg/cluster.h).
 * The same program runs either way: create the scene, attach it to the
 * cluster if there is one, write from any thread of any rank, call
 * sg_wall_frame on every rank.
 *
 * Threads.  A wall belongs to the thread that created it; with a cluster,
 * sg_wall_create, sg_wall_frame and sg_wall_destroy are collective: every
 * rank calls them, in the same order.  A frame waits for writers as a
 * pipe's frame does on each backend (sg/pipe.h): on mutex each tile's
 * frame is a reader section, on rcu and epoch tiles never wait for
 * writers; and it is refused inside the caller's transaction or reader
 * section (SG_ESTATE).  Every wall call answers SG_EINVAL for a NULL wall;
 * destroy, frame and flush answer SG_ETHREAD from another thread
 * (read_image and stats_get are not checked: call them from the wall's
 * thread too).
 */
#ifndef SG_WALL_H
#define SG_WALL_H

#include "sg/pipe.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A tiled display: one pipe per tile (opaque). */
typedef struct sg_wall sg_wall;
/** One scene on many MPI ranks (sg/cluster.h; opaque). */
typedef struct sg_cluster sg_cluster;

/** The deepest pipeline a cluster's wall may run (sg_wall_config.latency). */
#define SG_WALL_LATENCY_MAX 4

/** A wall's configuration (sg_wall_config_default gives the defaults). */
typedef struct sg_wall_config {
	int cols;                       /**< tiles across */
	int rows;                       /**< tiles down */
	int tile_width;                 /**< pixels of one tile, across */
	int tile_height;                /**< pixels of one tile, down */
	sg_pipe_config pipe;            /**< every tile's mode, passes, retained path, clear
	                                   (its size and tile fields are the wall's) */
	sg_cluster *cluster;            /**< NULL: all tiles in this process */
	int gather;                     /**< 1 (default): assemble the wall image on rank 0 */
	int latency;                    /**< 0 (default) to SG_WALL_LATENCY_MAX, with a
	                                   cluster: see sg_wall_frame */
} sg_wall_config;

/** Fills `cfg` for cols x rows tiles of tile_width x tile_height pixels,
 * each tile's pipe with sg_pipe_config_default's settings, no cluster,
 * gather on, latency 0 (NULL: does nothing). */
void sg_wall_config_default(sg_wall_config *cfg, int cols, int rows, int tile_width, int tile_height);

/**
 * Creates a wall on scene `s` into `*out`: one pipe per local tile, each
 * in a thread of its own.  The calling thread owns the wall; with a
 * cluster, collective.
 *
 * Errors: SG_EINVAL (a NULL argument, a bad geometry, latency out of
 * range, stereo pairs), SG_EBUSY (a wall with latency > 0 beside another
 * wall of its cluster), SG_ENOMEM (no memory or thread), and the tiles'
 * sg_pipe_create errors (SG_EGL, ...); with a cluster, SG_ETIMEDOUT and
 * SG_EREMOTE.
 */
sg_status sg_wall_create(sg_scene *s, const sg_wall_config *cfg, sg_wall **out);
/** Stops the tiles' threads and destroys their pipes.  NULL is accepted. */
sg_status sg_wall_destroy(sg_wall *w);

/** Renders one frame on every tile from one snapshot and waits for all of
 * them (and, with a cluster, for every rank's tiles and the gather).
 *
 * Latency L > 0 (a cluster's wall): the collectives run L frames behind,
 * so that ranks are not held in lockstep — a rank a little ahead draws its
 * next frames instead of waiting for the slowest, and ranks may drift up
 * to L frames apart.  Frame N's call returns once this rank's tiles of N
 * are drawn and every rank's tiles of N-L are done; the wall image is then
 * frame N-L's; frame N draws the snapshot the ranks agreed on while frame
 * N-L drew (every tile still draws one and the same version).  A writer's
 * commit shows L frames later than with latency 0.  Without a cluster,
 * latency has no effect.  A wall with latency > 0 must be its cluster's
 * only wall: its collectives in flight are the cluster's, so creating it
 * beside another wall of the cluster, or another wall beside it, answers
 * SG_EBUSY.
 *
 * Errors: SG_ESTATE (inside the caller's transaction or reader section),
 * a tile's frame error (SG_ESTALE for a root that is not a live node,
 * SG_ENOMEM); with a cluster SG_ETIMEDOUT and SG_EREMOTE. */
sg_status sg_wall_frame(sg_wall *w, sg_node root);

/** Latency L: completes the frames whose swap barriers and gathers are
 * still in flight, so that sg_wall_read_image gives the last frame drawn.
 * Collective (every rank calls it).  A wall without a cluster whose tiles
 * run in a latency mode (SG_MODE_MULTISTAGE_PARALLEL, SG_MODE_VIEW_PARALLEL:
 * a frame's call completes the previous frame's image, as a pipe's does)
 * completes the frame still in the tiles' pipes, which becomes the wall
 * image.  Otherwise it does nothing. */
sg_status sg_wall_flush(sg_wall *w);

/**
 * The last frame's whole wall (cols*tile_width x rows*tile_height, rows
 * top-down) into `out` (free with sg_image_free).  With a cluster, on rank 0
 * only (SG_ENOENT elsewhere, and without gather); SG_ENOENT before a frame
 * has completed an image (the first L frames with latency L, the first
 * frame with the tiles in a latency mode).  `out` is empty or an earlier
 * image, reused if it has the wall's size (as sg_pipe_read_image's).
 * Errors: SG_EINVAL (a NULL argument), SG_ENOENT (out unchanged),
 * SG_ENOMEM (out left empty).
 */
sg_status sg_wall_read_image(sg_wall *w, sg_image *out);

/** A wall's counters (sg_wall_stats_get). */
typedef struct sg_wall_stats {
	uint64_t frames;       /**< frames completed */
	uint64_t seq;          /**< the snapshot the wall image shows (every tile drew
	                          it), in every mode, local or clustered: with
	                          latency L or tiles in a latency mode, older than
	                          the frame just drawn; 0 while there is no image */
	int tiles;             /**< tiles of the wall */
	int local_tiles;       /**< tiles this process draws */
	uint64_t sync_ns;      /**< last frame: agreeing on the snapshot (cluster) */
	uint64_t render_ns;    /**< last frame: this process's tiles */
	uint64_t swap_ns;      /**< last frame: waiting at the swap barrier (when
	                          gathering: the barrier and the tiles' transfer
	                          to rank 0, which overlap) */
	uint64_t gather_ns;    /**< last frame: assembling the wall image, the rest */
	uint64_t swap_ns_total; /**< swap_ns summed over every frame */
	uint64_t sync_ns_total; /**< sync_ns summed over every frame */
} sg_wall_stats;

/** Copies the wall's counters into `*out`.  Errors: SG_EINVAL (a NULL
 * argument). */
sg_status sg_wall_stats_get(sg_wall *w, sg_wall_stats *out);

#ifdef __cplusplus
}
#endif
#endif
