/**
 * @file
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
 *
 * Every call here is a writer call or a getter as sg/txn.h defines them:
 * any thread may make it, and what it waits for on each backend and the
 * errors every such call may answer are said there once.  Each call below
 * names only the errors of its own.
 */
#ifndef SG_NODE_H
#define SG_NODE_H

#include "sg/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Longest node name in bytes, the terminating NUL included. */
#define SG_NAME_MAX 64

/** What a node draws of its children. */
typedef enum sg_node_kind {
	SG_NODE_GROUP = 0, /**< draws every child */
	SG_NODE_SWITCH,    /**< draws one child (sg_node_set_switch) */
	SG_NODE_LOD,       /**< draws one child chosen by distance or size */
} sg_node_kind;

/** Traversal masks: which render passes and stereo channels reach a node. */
enum {
	SG_PASS_OPAQUE      = 1u << 0, /**< the opaque 3D pass */
	SG_PASS_TRANSPARENT = 1u << 1, /**< the transparent 3D pass (opacity < 1) */
	SG_PASS_2D          = 1u << 2, /**< the 2D pass (a 2D camera above) */
	SG_PASS_ALL         = 7u,      /**< every pass */
	SG_CHANNEL_LEFT     = 1u << 8, /**< the left eye (and mono) */
	SG_CHANNEL_RIGHT    = 1u << 9, /**< the right eye */
	SG_CHANNEL_BOTH     = 3u << 8, /**< both eyes */
	SG_MASK_DEFAULT     = SG_PASS_ALL | SG_CHANNEL_BOTH, /**< a new node's mask */
};

/** A node's bounds (sg_node_get_bounds), in the node's own frame. */
typedef struct sg_bounds {
	float min[3];    /**< axis-aligned box: smallest corner */
	float max[3];    /**< axis-aligned box: largest corner */
	float center[3]; /**< bounding sphere: centre (the box's) */
	float radius;    /**< bounding sphere: radius */
	int empty;       /**< 1: nothing below this node has geometry */
} sg_bounds;

/** Creates a node (a group, no name, identity transform, mask
 * SG_MASK_DEFAULT) into `*out`.  Writer call.
 * Errors: SG_EINVAL (out NULL), SG_EFULL (the node pool is full). */
sg_status sg_node_create(sg_scene *s, sg_node *out);

/**
 * Destroys a node: it is detached from its parents, its children and
 * primitives are detached from it (they live on; destroy them separately).
 * Writer call; a frame that is drawing the node keeps its version until
 * it is done.
 *
 * Errors: SG_EBUSY if the calling thread holds the node's lock (unlock it
 * first); waits if another thread holds a lock on it or on a parent or
 * child (SG_EBUSY inside a transaction).
 */
sg_status sg_node_destroy(sg_scene *s, sg_node n);

/**
 * Topology: makes `child` a child of `parent` (after its other children).
 * Writer call; waits for another thread's lock on either node.
 * Errors: SG_ECYCLE if parent == child or parent lies below child,
 * SG_EEXIST if child is already a child of parent.
 */
sg_status sg_node_add_child(sg_scene *s, sg_node parent, sg_node child);
/** Removes `child` from `parent`'s children; the child lives on.  Writer
 * call.  Errors: SG_ENOENT if it is not a child of parent. */
sg_status sg_node_remove_child(sg_scene *s, sg_node parent, sg_node child);
/** Makes node `n` hold primitive `p` (a primitive may be held by several
 * nodes).  Writer call.  Errors: SG_EEXIST if n holds p already. */
sg_status sg_node_add_prim(sg_scene *s, sg_node n, sg_prim p);
/** Makes node `n` drop primitive `p`; p lives on.  Writer call.
 * Errors: SG_ENOENT if n does not hold p. */
sg_status sg_node_remove_prim(sg_scene *s, sg_node n, sg_prim p);

/**
 * Merge (paper 4.4): a loader thread builds a detached subgraph — rooted at
 * `sub`, which has no parent and is not reachable from `parent` — then makes
 * it visible under `parent` in one call.  Writer call.
 * Errors: SG_EINVAL if `sub` has a parent; SG_ECYCLE and SG_EEXIST as for
 * sg_node_add_child.
 */
sg_status sg_node_merge(sg_scene *s, sg_node parent, sg_node sub);

/**
 * Copies up to `cap` of n's children, in order, into `out` and sets
 * `*count` to how many there are (which may exceed cap: call again with a
 * larger array).  out may be NULL when cap is 0.  Getter.
 * Errors: SG_EINVAL (count NULL, or out NULL with cap > 0).
 */
sg_status sg_node_get_children(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count);
/** n's parents, as sg_node_get_children gives children (same errors).
 * Getter. */
sg_status sg_node_get_parents(sg_scene *s, sg_node n, sg_node *out, size_t cap, size_t *count);
/** The primitives n holds, as sg_node_get_children gives children (same
 * errors).  Getter. */
sg_status sg_node_get_prims(sg_scene *s, sg_node n, sg_prim *out, size_t cap, size_t *count);

/** Sets the node's name, copied: at most SG_NAME_MAX-1 bytes.  Writer
 * call.  Errors: SG_EINVAL (name NULL or longer). */
sg_status sg_node_set_name(sg_scene *s, sg_node n, const char *name);
/** Copies the node's name ("" if never set) into `buf` of `cap` bytes,
 * NUL-terminated.  Getter.  Errors: SG_EINVAL (buf NULL, cap 0, or the
 * name does not fit). */
sg_status sg_node_get_name(sg_scene *s, sg_node n, char *buf, size_t cap);

/*
 * Transform.  The node's local matrix is T * R * S * M: translation,
 * rotation (axis-angle or quaternion), scale, and an explicit matrix M
 * (identity by default).  Matrices are column-major, as OpenGL's.  Each
 * setter replaces its own factor and keeps the others; all are writer
 * calls that answer SG_EINVAL for a NULL or non-finite argument.
 */
/** Sets the explicit matrix M (16 floats, column-major).  Writer call.
 * Errors: SG_EINVAL (m NULL or not finite). */
sg_status sg_node_set_matrix(sg_scene *s, sg_node n, const float m[16]);
/** Sets the translation T.  Writer call.
 * Errors: SG_EINVAL (t NULL or not finite). */
sg_status sg_node_set_translate(sg_scene *s, sg_node n, const float t[3]);
/** Sets the rotation R: `angle_rad` radians about `axis` (any non-zero
 * length).  Writer call.  Errors: SG_EINVAL (axis NULL or zero, axis or
 * angle not finite). */
sg_status sg_node_set_rotate(sg_scene *s, sg_node n, float angle_rad, const float axis[3]);
/** Sets the rotation R from quaternion `q` (x y z w), normalized by the
 * call.  Writer call.  Errors: SG_EINVAL (q NULL, zero or not finite). */
sg_status sg_node_set_rotate_quat(sg_scene *s, sg_node n, const float q[4]); /* x y z w */
/** Sets the scale S (per axis).  Writer call.
 * Errors: SG_EINVAL (sc NULL or not finite). */
sg_status sg_node_set_scale(sg_scene *s, sg_node n, const float sc[3]);
/** The composed local matrix T*R*S*M, column-major.  Getter.
 * Errors: SG_EINVAL (out NULL). */
sg_status sg_node_get_local_matrix(sg_scene *s, sg_node n, float out[16]);

/** Bounds of primitives and children, in the node's own frame (before its
 * transform).  Kept current by every change below the node.  Getter.
 * Errors: SG_EINVAL (out NULL). */
sg_status sg_node_get_bounds(sg_scene *s, sg_node n, sg_bounds *out);

/** Sets the node's traversal mask (SG_PASS_* and SG_CHANNEL_* bits): a
 * pass or eye whose bit is clear skips the node's subtree.  Writer call.
 * Errors: SG_EINVAL (a bit that is neither). */
sg_status sg_node_set_mask(sg_scene *s, sg_node n, uint32_t mask);
/** The node's traversal mask.  Getter.  Errors: SG_EINVAL (mask NULL). */
sg_status sg_node_get_mask(sg_scene *s, sg_node n, uint32_t *mask);

/** Switch: `index` is the child drawn, -1 for none (an index past the
 * last child draws none).  Makes the node a switch.  Writer call.
 * Errors: SG_EINVAL (index < -1). */
sg_status sg_node_set_switch(sg_scene *s, sg_node n, int index);

/** What an LOD node's thresholds measure (sg_node_set_lod). */
typedef enum sg_lod_mode {
	SG_LOD_DISTANCE = 0, /**< eye distance to the bounds' centre, world units */
	SG_LOD_PIXELS,       /**< projected diameter of the bounding sphere, pixels */
} sg_lod_mode;
/** Most thresholds (so children chosen from) of one LOD node. */
#define SG_LOD_MAX 8
/**
 * LOD: makes the node an LOD node with `count` thresholds (1..SG_LOD_MAX,
 * all > 0).  DISTANCE (t strictly increasing): child i is drawn when
 * t[i-1] <= d < t[i] (t[-1] = 0), none beyond the last.  PIXELS (t strictly
 * decreasing): child i is drawn when t[i-1] > size >= t[i] (t[-1] = inf),
 * none below the last.  Either way child 0 is the finest level.  Writer
 * call.  Errors: SG_EINVAL (bad mode, t NULL, count out of range, or
 * thresholds not finite, not > 0 or not strictly ordered).
 */
sg_status sg_node_set_lod(sg_scene *s, sg_node n, sg_lod_mode mode, const float *t, int count);
/** Makes the node a plain group again: it draws every child.  Writer
 * call. */
sg_status sg_node_set_group(sg_scene *s, sg_node n);
/** The node's kind.  Getter.  Errors: SG_EINVAL (kind NULL). */
sg_status sg_node_get_kind(sg_scene *s, sg_node n, sg_node_kind *kind);

/** Sets a caller-owned value on the node (0 at creation; tests use it as
 * a counter).  Writer call. */
sg_status sg_node_set_user(sg_scene *s, sg_node n, uint64_t value);
/** The node's caller-owned value.  Getter.  Errors: SG_EINVAL (value NULL). */
sg_status sg_node_get_user(sg_scene *s, sg_node n, uint64_t *value);

/**
 * Node lock (paper 4.4): a writer holds it while it edits several
 * attributes of one node.  While held, other threads' writer calls on this
 * node wait (inside a transaction they answer SG_EBUSY, since waiting there
 * could deadlock).  It is recursive for its owner.  Readers are not
 * blocked: they see only committed state.  Taking it is a writer call: it
 * waits for the writer serialization as every writer call does (sg/txn.h),
 * and for another thread's lock on the node or a subtree lock above it
 * (SG_EBUSY instead inside a transaction or while the caller holds a
 * lock: no hold-and-wait, sg/lock.h).
 */
sg_status sg_node_lock(sg_scene *s, sg_node n);
/** sg_node_lock without waiting for another thread's lock: SG_EBUSY
 * instead.  It still waits for the writer serialization. */
sg_status sg_node_trylock(sg_scene *s, sg_node n);
/** Releases one level of the caller's lock on n; other threads' waiting
 * calls go on when the last level goes.  Writer call.
 * Errors: SG_ESTATE if the caller does not hold n's lock. */
sg_status sg_node_unlock(sg_scene *s, sg_node n); /* SG_ESTATE if not owner */

#ifdef __cplusplus
}
#endif
#endif
