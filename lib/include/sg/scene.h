/*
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
 * every call; it never reaches another object that reuses the slot.
 */
#ifndef SG_SCENE_H
#define SG_SCENE_H

#include <stddef.h>
#include <stdint.h>
#include "sg/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sg_scene sg_scene;

/* Handles: 0 is the null handle.  Compare with sg_handle_eq or ->id. */
typedef struct sg_node    { uint64_t id; } sg_node;
typedef struct sg_prim    { uint64_t id; } sg_prim;
typedef struct sg_texture { uint64_t id; } sg_texture;

#define SG_NULL_NODE    ((sg_node){0})
#define SG_NULL_PRIM    ((sg_prim){0})
#define SG_NULL_TEXTURE ((sg_texture){0})

/*
 * Pool policy.  A pool starts with `initial` slots.  When it is full and
 * `grow` is set, it grows by blocks of `block` slots up to `max` slots; with
 * `grow` clear, or at `max`, creation answers SG_EFULL.  Slots never move, so
 * readers index them while the pool grows.
 */
typedef struct sg_pool_config {
	uint32_t initial; /* slots preallocated at init (default 1024) */
	uint32_t block;   /* growth step (default 1024) */
	uint32_t max;     /* hard cap (default 1 << 22) */
	int grow;         /* 1: grow by blocks, 0: SG_EFULL when full */
} sg_pool_config;

typedef struct sg_scene_config {
	sg_pool_config nodes, prims, textures;
} sg_scene_config;

/* Fills `cfg` with the defaults documented above. */
void sg_scene_config_default(sg_scene_config *cfg);

/* Creates a scene; cfg may be NULL for the defaults. */
sg_status sg_scene_create(const sg_scene_config *cfg, sg_scene **out);

/*
 * Destroys the scene and everything in it.  No other thread may use the
 * scene or any of its handles during or after the call; pipes attached to
 * the scene must be destroyed first (SG_EBUSY otherwise, nothing freed).
 * NULL is accepted.
 */
sg_status sg_scene_destroy(sg_scene *scene);

/* The synchronization backend this library was built with: "mutex", "rcu"... */
const char *sg_backend_name(void);

/*
 * Blocks until everything retired before the call (superseded versions,
 * destroyed objects) has been reclaimed, which needs every frame that could
 * see it to have finished.  Must not be called from inside a reader section
 * or a transaction (SG_ESTATE).  Tests and teardown use it; normal programs
 * never need to.
 */
sg_status sg_scene_quiesce(sg_scene *scene);

/* Counters for tests, benchmarks and leak hunting. */
typedef struct sg_scene_stats {
	uint64_t nodes, prims, textures; /* objects alive (created, not destroyed) */
	uint64_t node_slots, prim_slots, texture_slots; /* slots allocated in pools */
	uint64_t versions_live;   /* published versions not yet reclaimed */
	uint64_t retired_pending; /* retired, waiting for readers to move on */
	uint64_t commits;         /* transactions committed */
	uint64_t seq;             /* current committed version number */
} sg_scene_stats;

/*
 * Objects, slots, commits and seq as of the last transaction's end
 * (committed or aborted: an open transaction's own creations are not in
 * them); versions_live and retired_pending as they are now.  Any thread;
 * refused inside a transaction or reader section (SG_ESTATE, out as it
 * was).  Waits for no writer and no frame on any backend: the writer
 * publishes the counters at the end of each transaction and this call reads
 * the latest, so a thread that polls stats never blocks behind an open
 * transaction (and, on mutex, behind frames).
 */
sg_status sg_scene_stats_get(sg_scene *scene, sg_scene_stats *out);

#ifdef __cplusplus
}
#endif
#endif
