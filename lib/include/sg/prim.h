/**
 * @file
 * sg/prim.h — primitives: the heavy payload (paper 4.1, 4.4).
 *
 * A primitive is a draw method and its vertex arrays: positions (3 floats
 * per vertex), normals (3), colours (RGBA, 4 floats), texture coordinates
 * (2) and, for indexed triangles, 32-bit indices; plus an optional texture.
 * Arrays are immutable once set: replacing or editing one makes a new array,
 * so a frame that is drawing the old one keeps it until it is done.
 *
 * Data passed in is copied (SG_COPY), or borrowed (SG_BORROW): the library
 * keeps the caller's pointer and calls `free_fn(data, free_arg)` once no
 * version of the primitive and no frame can use it any more.  A borrowed
 * array must not be changed by the caller after the call.
 *
 * Every change gives the primitive a new context cache key (paper 4.3),
 * from which each pipe learns that its retained GL object is stale.
 * Updates of payload are serialized by the manager: callers need no lock.
 *
 * Every setter here is a writer call and every getter a getter, as
 * sg/txn.h defines them (threads, waits, common errors).  A writer call on
 * a primitive also meets the subtree locks above every node that holds it
 * (sg/lock.h).
 */
#ifndef SG_PRIM_H
#define SG_PRIM_H

#include "sg/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A primitive's draw method, as OpenGL's. */
typedef enum sg_prim_type {
	SG_POINTS = 0,        /**< one point per vertex */
	SG_LINES,             /**< a segment per two vertices */
	SG_LINE_STRIP,        /**< a polyline */
	SG_TRIANGLES,         /**< a triangle per three vertices */
	SG_TRIANGLE_STRIP,    /**< a strip of triangles */
	SG_INDEXED_TRIANGLES, /**< a triangle per three indices (SG_ATTR_INDEX) */
	SG_QUADS,             /**< a quad per four vertices */
	SG_PRIM_TYPE_COUNT    /**< the number of types; not a type */
} sg_prim_type;

/** A primitive's arrays; `count`s are in elements of the sizes below. */
typedef enum sg_attrib {
	SG_ATTR_POSITION = 0, /**< 3 floats */
	SG_ATTR_NORMAL,       /**< 3 floats */
	SG_ATTR_COLOR,        /**< 4 floats */
	SG_ATTR_TEXCOORD,     /**< 2 floats */
	SG_ATTR_INDEX,        /**< 1 uint32 */
	SG_ATTR_COUNT         /**< the number of arrays; not an array */
} sg_attrib;

/** Whether the library copies data passed in, or keeps the caller's. */
typedef enum sg_data_mode {
	SG_COPY = 0, /**< copied during the call */
	SG_BORROW    /**< kept; freed by the sg_free_fn when unused */
} sg_data_mode;
/** Frees borrowed data: called once, with the pointer and argument given
 * with the data, from the thread that drops its last use (the scene's
 * reclaimer thread, the call itself when it fails, sg_scene_destroy). */
typedef void (*sg_free_fn)(void *data, void *arg);

/** Creates a primitive of `type`, with no arrays and no texture, into
 * `*out`.  Writer call.  Errors: SG_EINVAL (out NULL, unknown type),
 * SG_EFULL (the primitive pool is full). */
sg_status sg_prim_create(sg_scene *s, sg_prim_type type, sg_prim *out);
/** Detaches the primitive from every node that holds it, then destroys
 * it; frames drawing it keep it until they are done.  Writer call; waits
 * for another thread's lock on any node that holds it. */
sg_status sg_prim_destroy(sg_scene *s, sg_prim p);

/**
 * Replaces one array.  `count` is in elements (vertices, or indices).
 * Non-index arrays other than positions must match the positions' count
 * when drawn; a mismatch is reported by the renderer, not here, so arrays
 * may be set in any order.  count 0 with data NULL removes the array.
 * With SG_BORROW, free_fn (may be NULL) is called as described above, also
 * when the call fails.  Writer call.
 *
 * Errors: SG_EINVAL (unknown attribute or mode, data NULL with count > 0
 * or non-NULL with count 0, count too large, floats not finite).
 */
sg_status sg_prim_set_array(sg_scene *s, sg_prim p, sg_attrib a, const void *data, uint32_t count,
                            sg_data_mode mode, sg_free_fn free_fn, void *free_arg);

/** Overwrites elements [first, first+count) of an existing array with
 * `data` (copied: a new array, so frames drawing the old one keep it).
 * Writer call.  Both refusals on the range are decided before `data` is
 * read, so it need hold only the elements of a range that fits.
 * Errors: SG_EINVAL (bad attribute, data NULL, count 0, floats not finite,
 * range outside the array), SG_ENOENT (the primitive has no such array). */
sg_status sg_prim_edit_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, const void *data,
                             uint32_t count);

/** Elements currently in an array (0 if absent).  Getter.
 * Errors: SG_EINVAL (bad attribute, count NULL). */
sg_status sg_prim_get_count(sg_scene *s, sg_prim p, sg_attrib a, uint32_t *count);
/** Copies elements [first, first+count) of an array into `out`.  Getter.
 * Errors: SG_EINVAL (bad attribute, out NULL with count > 0, range outside
 * the array), SG_ENOENT (the primitive has no such array, as for
 * sg_prim_edit_array; except the empty read first = count = 0). */
sg_status sg_prim_read_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, void *out,
                             uint32_t count);

/** Draws the primitive with texture `t` (with its texture coordinates);
 * SG_NULL_TEXTURE clears.  Writer call.  Errors: SG_ESTALE also for a
 * destroyed texture. */
sg_status sg_prim_set_texture(sg_scene *s, sg_prim p, sg_texture t); /* SG_NULL_TEXTURE clears */
/** The primitive's draw method.  Getter.  Errors: SG_EINVAL (type NULL). */
sg_status sg_prim_get_type(sg_scene *s, sg_prim p, sg_prim_type *type);
/** The current context cache key; a new one after every change.  Getter.
 * Errors: SG_EINVAL (key NULL). */
sg_status sg_prim_get_key(sg_scene *s, sg_prim p, uint64_t *key);

/** Box of the positions (primitive's frame).  Getter.
 * Errors: SG_EINVAL (NULL argument), SG_ENOENT (no positions). */
sg_status sg_prim_get_bounds(sg_scene *s, sg_prim p, float min[3], float max[3]);

#ifdef __cplusplus
}
#endif
#endif
