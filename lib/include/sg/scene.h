/**
 * @file
 * sg/scene.h — the scene: one component manager and the graph it brokers.
 *
 * The scene owns preallocated pools of nodes, primitives and textures
 * (paper 4.2).  Every create, destroy, attribute change and topology change
 * goes through it; it serializes writers, publishes their changes to readers
 * through the synchronization backend chosen at build time, and reclaims
 * what readers can no longer see.
 *
 * Handles (sg_node, sg_prim, sg_texture) are values: a pool slot and a
 * generation.  A handle whose object was destroyed answers SG_ESTALE from
 * every call; it never reaches another object that reuses the slot.  Two
 * handles name the same object exactly when their ids are equal: compare
 * `a.id == b.id` (there is no comparison function).
 *
 * Backends.  How writers and readers share the scene is chosen at build
 * time (sg_backend_name() says which): `mutex`, the paper's policy
 * enforced by a writer-preferring rwlock — writers wait until no frame or
 * reader section is open, and readers wait for an open transaction; `rcu`
 * (liburcu) and `epoch` (ConcurrencyKit's ck_epoch) — writers wait only
 * for each other and readers never wait.  Every backend gives the same
 * snapshots and the same results; only who waits for whom differs.
 *
 * Threads.  Every call here may be made from any thread; the scene's own
 * rules for each are said below.
 */
#ifndef SG_SCENE_H
#define SG_SCENE_H

#include <stddef.h>
#include <stdint.h>
#include "sg/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The scene: pools, graph, writer serialization, reclaimer (opaque). */
typedef struct sg_scene sg_scene;

/*
 * Handles: 0 is the null handle.  Two handles name the same object exactly
 * when their ids are equal: compare `a.id == b.id`.
 */
/** A node's handle (sg/node.h); `id` 0 is the null node. */
typedef struct sg_node    { uint64_t id; /**< slot and generation; 0: null */ } sg_node;
/** A primitive's handle (sg/prim.h); `id` 0 is the null primitive. */
typedef struct sg_prim    { uint64_t id; /**< slot and generation; 0: null */ } sg_prim;
/** A texture's handle (sg/texture.h); `id` 0 is the null texture. */
typedef struct sg_texture { uint64_t id; /**< slot and generation; 0: null */ } sg_texture;

/** The null node handle; every call answers SG_ESTALE for it. */
#define SG_NULL_NODE    ((sg_node){0})
/** The null primitive handle. */
#define SG_NULL_PRIM    ((sg_prim){0})
/** The null texture handle (sg_prim_set_texture: no texture). */
#define SG_NULL_TEXTURE ((sg_texture){0})

/** The most slots a pool holds (2^26, 67M: scenes of 10^7 nodes and
 * more); memory is taken as the pool grows, about 56 bytes a slot. */
#define SG_POOL_SLOT_LIMIT (1u << 26)

/**
 * Pool policy.  A pool starts with `initial` slots.  When it is full and
 * `grow` is set, it grows by blocks of `block` slots up to `max` slots
 * (at most SG_POOL_SLOT_LIMIT); with `grow` clear, or at `max`, creation
 * answers SG_EFULL.  Slots never move, so readers index them while the
 * pool grows.
 */
typedef struct sg_pool_config {
	uint32_t initial; /**< slots preallocated at init (default 1024) */
	uint32_t block;   /**< growth step (default 1024) */
	uint32_t max;     /**< hard cap (default SG_POOL_SLOT_LIMIT) */
	int grow;         /**< 1: grow by blocks, 0: SG_EFULL when full */
} sg_pool_config;

/** A scene's pools: one policy per kind of object. */
typedef struct sg_scene_config {
	sg_pool_config nodes;    /**< node pool */
	sg_pool_config prims;    /**< primitive pool */
	sg_pool_config textures; /**< texture pool */
} sg_scene_config;

/** Fills `cfg` with the defaults documented above (NULL: does nothing). */
void sg_scene_config_default(sg_scene_config *cfg);

/**
 * Creates a scene into `*out`; cfg may be NULL for the defaults.  Starts
 * the scene's reclaimer thread.
 *
 * Errors: SG_EINVAL (out NULL; a pool with max 0, initial > max, max above
 * the pool's limit, or grow set with block 0), SG_ENOMEM (no memory or no
 * thread).
 */
sg_status sg_scene_create(const sg_scene_config *cfg, sg_scene **out);

/**
 * Destroys the scene and everything in it, after the reclaimer has freed
 * what it still holds.  No other thread may use the scene or any of its
 * handles during or after the call; pipes and walls on the scene must be
 * destroyed first.  NULL is accepted.
 *
 * Errors: SG_EBUSY (a pipe is still attached; nothing freed), SG_ESTATE
 * (called inside a transaction or reader section).
 */
sg_status sg_scene_destroy(sg_scene *scene);

/**
 * The synchronization backend this library was built with: "mutex", "rcu"
 * or "epoch".  Any thread, any time.
 */
const char *sg_backend_name(void);

/** What a backend promises: bits of sg_backend_caps(). */
enum sg_backend_cap {
	/** A writer never waits for a pipe's frame or an open reader
	 * section, nor a frame for a writer: both go on at once and each frame
	 * renders one committed version (rcu, epoch).  Without it (mutex, the
	 * paper's policy) a commit waits for the frames in progress and a
	 * frame for the writer holding the write lock (sg/txn.h). */
	SG_CAP_WRITERS_OVERLAP_READERS = 1u << 0,
};

/**
 * The promises of the backend this library was built with: SG_CAP_* bits,
 * so that a program (or a test that applies to one kind of backend) asks
 * what it may rely on rather than comparing sg_backend_name()'s string.
 * Any thread, any time.
 */
unsigned sg_backend_caps(void);

/**
 * Blocks until everything retired before the call (superseded versions,
 * destroyed objects) has been reclaimed, which needs every frame and
 * reader section that could see it to have finished: on every backend it
 * waits for those frames.  Tests and teardown use it; normal programs
 * never need to.  Any thread.
 *
 * Errors: SG_EINVAL (scene NULL), SG_ESTATE (called inside a transaction
 * or reader section, which would wait for itself).
 */
sg_status sg_scene_quiesce(sg_scene *scene);

/** Counters for tests, benchmarks and leak hunting. */
typedef struct sg_scene_stats {
	uint64_t nodes;           /**< nodes alive (created, not destroyed) */
	uint64_t prims;           /**< primitives alive */
	uint64_t textures;        /**< textures alive */
	uint64_t node_slots;      /**< slots allocated in the node pool */
	uint64_t prim_slots;      /**< slots allocated in the primitive pool */
	uint64_t texture_slots;   /**< slots allocated in the texture pool */
	uint64_t versions_live;   /**< published versions not yet reclaimed */
	uint64_t retired_pending; /**< retired, waiting for readers to move on */
	uint64_t commits;         /**< transactions committed */
	uint64_t seq;             /**< current committed version number */
} sg_scene_stats;

/**
 * Copies the scene's counters into `*out`: objects, slots, commits and seq
 * as of the last transaction's end
 * (committed or aborted: an open transaction's own creations are not in
 * them); versions_live and retired_pending as they are now.  Any thread;
 * refused inside a transaction or reader section (SG_ESTATE, out as it
 * was).  Waits for no writer and no frame on any backend: the writer
 * publishes the counters at the end of each transaction and this call reads
 * the latest, so a thread that polls stats never blocks behind an open
 * transaction (and, on mutex, behind frames).
 *
 * Errors: SG_EINVAL (a NULL argument), SG_ESTATE (inside a transaction or
 * a reader section).
 */
sg_status sg_scene_stats_get(sg_scene *scene, sg_scene_stats *out);

/** The node versions' arena (sg_arena_stats_get). */
typedef struct sg_arena_stats {
	size_t mapped; /**< bytes of chunks mapped, free blocks in them included */
	size_t used;   /**< bytes of blocks that hold a node version */
} sg_arena_stats;

/**
 * Node versions live outside malloc's heap, so mallinfo2 and malloc's
 * statistics do not count them: in an arena of 2 MiB chunks, advised as
 * transparent huge pages and shared by every scene of the process, carved
 * into 128-byte blocks.  This copies its figures into `*out` (NULL: does
 * nothing).  `used` is the analogue of the heap's bytes in use; `mapped`
 * of what the heap holds from the kernel: a freed block goes back to the
 * arena's free list, not to the kernel, so the arena keeps its peak while
 * any node version is live, and unmaps every chunk when the last is
 * reclaimed (sg_scene_destroy of the last scene).  A program that measures
 * its memory adds these to the heap's figures.  Any thread.
 */
void sg_arena_stats_get(sg_arena_stats *out);

#ifdef __cplusplus
}
#endif
#endif
