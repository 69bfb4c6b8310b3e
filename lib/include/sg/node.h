/*
 * sg/node.h — nodes: the graph's interior.
 *
 * A node has a name, children (other nodes; a node may have several
 * parents, the graph is a DAG and never cyclic), primitives, a transform,
 * traversal masks, a kind (group, switch, LOD), optional scene parameters
 * (sg/params.h), render properties and callbacks.  Its bounds cover its
 * primitives and children in its own frame and are kept current by the
 * manager on every change below it.
 *
 * Every setter is a writer call: it is serialized with other writers and
 * published to readers whole (sg/txn.h).  Inside a transaction a setter's
 * effect is visible to the calling thread's getters at once and to everybody
 * else at commit.  Getters read the latest committed state, or the caller's
 * own uncommitted state inside its transaction.
 */
#ifndef SG_NODE_H
#define SG_NODE_H

#include "sg/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SG_NAME_MAX 64 /* bytes, terminating NUL included */

typedef enum sg_node_kind {
	SG_NODE_GROUP = 0, /* draws every child */
	SG_NODE_SWITCH,    /* draws one child (sg_node_set_switch) */
	SG_NODE_LOD,       /* draws one child chosen by distance or size */
} sg_node_kind;

/* Traversal masks: which render passes and stereo channels reach a node. */
enum {
	SG_PASS_OPAQUE      = 1u << 0,
	SG_PASS_TRANSPARENT = 1u << 1,
	SG_PASS_2D          = 1u << 2,
	SG_PASS_ALL         = 7u,
	SG_CHANNEL_LEFT     = 1u << 8,
	SG_CHANNEL_RIGHT    = 1u << 9,
	SG_CHANNEL_BOTH     = 3u << 8,
	SG_MASK_DEFAULT     = SG_PASS_ALL | SG_CHANNEL_BOTH,
};

typedef struct sg_bounds {
	float min[3], max[3]; /* axis-aligned box */
	float center[3];      /* bounding sphere */
	float radius;
	int empty;            /* 1: nothing below this node has geometry */
} sg_bounds;

sg_status sg_node_create(sg_scene *s, sg_node *out);

/*
 * Destroys a node: it is detached from its parents, its children and
 * primitives are detached from it (they live on; destroy them separately).
 * SG_EBUSY if the calling thread holds the node's lock; waits if another
 * thread holds it (SG_EBUSY inside a transaction).
 */
sg_status sg_node_destroy(sg_scene *s, sg_node n);

/* Topology.  add_child answers SG_ECYCLE if parent == child or parent lies
 * below child, SG_EEXIST if child is already a child of parent. */
sg_status sg_node_add_child(sg_scene *s, sg_node parent, sg_node child);
sg_status sg_node_remove_child(sg_scene *s, sg_node parent, sg_node child);
sg_status sg_node_add_prim(sg_scene *s, sg_node n, sg_prim p);
sg_status sg_node_remove_prim(sg_scene *s, sg_node n, sg_prim p);

/*
 * Merge (paper 4.4): a loader thread builds a detached subgraph — rooted at
 * `sub`, which has no parent and is not reachable from `parent` — then makes
 * it visible under `parent` in one call.  SG_EINVAL if `sub` has a parent.
 */
sg_status sg_node_merge(sg_scene *s, sg_node parent, sg_node sub);

sg_status sg_node_get_children(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count);
sg_status sg_node_get_parents(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count);
sg_status sg_node_get_prims(sg_scene *s, sg_node n, sg_prim *out, size_t cap, size_t *count);

/* Name: at most SG_NAME_MAX-1 bytes (SG_EINVAL beyond). */
sg_status sg_node_set_name(sg_scene *s, sg_node n, const char *name);
sg_status sg_node_get_name(sg_scene *s, sg_node n, char *buf, size_t cap);

/*
 * Transform.  The node's local matrix is T * R * S * M: translation,
 * rotation (axis-angle or quaternion), scale, and an explicit matrix M
 * (identity by default).  Matrices are column-major, as OpenGL's.
 */
sg_status sg_node_set_matrix(sg_scene *s, sg_node n, const float m[16]);
sg_status sg_node_set_translate(sg_scene *s, sg_node n, const float t[3]);
sg_status sg_node_set_rotate(sg_scene *s, sg_node n, float angle_rad, const float axis[3]);
sg_status sg_node_set_rotate_quat(sg_scene *s, sg_node n, const float q[4]); /* x y z w */
sg_status sg_node_set_scale(sg_scene *s, sg_node n, const float sc[3]);
/* The composed local matrix T*R*S*M. */
sg_status sg_node_get_local_matrix(sg_scene *s, sg_node n, float out[16]);

/* Bounds of primitives and children, in the node's own frame (before its
 * transform).  Kept current by every change below the node. */
sg_status sg_node_get_bounds(sg_scene *s, sg_node n, sg_bounds *out);

sg_status sg_node_set_mask(sg_scene *s, sg_node n, uint32_t mask);
sg_status sg_node_get_mask(sg_scene *s, sg_node n, uint32_t *mask);

/* Switch: `index` is the child drawn, -1 for none.  Makes the node a switch. */
sg_status sg_node_set_switch(sg_scene *s, sg_node n, int index);

typedef enum sg_lod_mode {
	SG_LOD_DISTANCE = 0, /* eye distance to the bounds' centre, world units */
	SG_LOD_PIXELS,       /* projected diameter of the bounding sphere, pixels */
} sg_lod_mode;
#define SG_LOD_MAX 8
/*
 * LOD: makes the node an LOD node with `count` thresholds (1..SG_LOD_MAX,
 * all > 0).  DISTANCE (t strictly increasing): child i is drawn when
 * t[i-1] <= d < t[i] (t[-1] = 0), none beyond the last.  PIXELS (t strictly
 * decreasing): child i is drawn when t[i-1] > size >= t[i] (t[-1] = inf),
 * none below the last.  Either way child 0 is the finest level.
 */
sg_status sg_node_set_lod(sg_scene *s, sg_node n, sg_lod_mode mode, const float *t, int count);
/* Makes the node a plain group again. */
sg_status sg_node_set_group(sg_scene *s, sg_node n);
sg_status sg_node_get_kind(sg_scene *s, sg_node n, sg_node_kind *kind);

/* A caller-owned value on each node (tests use it as a counter). */
sg_status sg_node_set_user(sg_scene *s, sg_node n, uint64_t value);
sg_status sg_node_get_user(sg_scene *s, sg_node n, uint64_t *value);

/*
 * Node lock (paper 4.4): a writer holds it while it edits several
 * attributes of one node.  While held, other threads' writer calls on this
 * node wait (inside a transaction they answer SG_EBUSY, since waiting there
 * could deadlock).  It is recursive for its owner.  Readers are not
 * blocked: they see only committed state.  trylock answers SG_EBUSY.
 */
sg_status sg_node_lock(sg_scene *s, sg_node n);
sg_status sg_node_trylock(sg_scene *s, sg_node n);
sg_status sg_node_unlock(sg_scene *s, sg_node n); /* SG_ESTATE if not owner */

#ifdef __cplusplus
}
#endif
#endif
