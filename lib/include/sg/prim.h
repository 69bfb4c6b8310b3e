/*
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
 */
#ifndef SG_PRIM_H
#define SG_PRIM_H

#include "sg/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sg_prim_type {
	SG_POINTS = 0,
	SG_LINES,
	SG_LINE_STRIP,
	SG_TRIANGLES,
	SG_TRIANGLE_STRIP,
	SG_INDEXED_TRIANGLES,
	SG_QUADS,
	SG_PRIM_TYPE_COUNT
} sg_prim_type;

typedef enum sg_attrib {
	SG_ATTR_POSITION = 0, /* 3 floats */
	SG_ATTR_NORMAL,       /* 3 floats */
	SG_ATTR_COLOR,        /* 4 floats */
	SG_ATTR_TEXCOORD,     /* 2 floats */
	SG_ATTR_INDEX,        /* 1 uint32 */
	SG_ATTR_COUNT
} sg_attrib;

typedef enum sg_data_mode { SG_COPY = 0, SG_BORROW } sg_data_mode;
typedef void (*sg_free_fn)(void *data, void *arg);

sg_status sg_prim_create(sg_scene *s, sg_prim_type type, sg_prim *out);
/* Detaches the primitive from every node that holds it, then destroys it. */
sg_status sg_prim_destroy(sg_scene *s, sg_prim p);

/*
 * Replaces one array.  `count` is in elements (vertices, or indices).
 * Non-index arrays other than positions must match the positions' count
 * when drawn; a mismatch is reported by the renderer, not here, so arrays
 * may be set in any order.  count 0 with data NULL removes the array.
 * With SG_BORROW, free_fn (may be NULL) is called as described above, also
 * when the call fails.
 */
sg_status sg_prim_set_array(sg_scene *s, sg_prim p, sg_attrib a, const void *data, uint32_t count,
                            sg_data_mode mode, sg_free_fn free_fn, void *free_arg);

/*
 * Edits elements [first, first+count) of an existing array (copy-on-write).
 * An absent array answers SG_ENOENT, a range outside the array SG_EINVAL;
 * both are decided before `data` is read, so it need hold only the
 * elements of a range that fits.
 */
sg_status sg_prim_edit_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, const void *data,
                             uint32_t count);

/* Elements currently in an array (0 if absent). */
sg_status sg_prim_get_count(sg_scene *s, sg_prim p, sg_attrib a, uint32_t *count);
/* Copies elements [first, first+count) of an array out.  An absent array
 * answers SG_ENOENT (as sg_prim_edit_array does), except for the empty
 * read first = count = 0; a range outside the array SG_EINVAL. */
sg_status sg_prim_read_array(sg_scene *s, sg_prim p, sg_attrib a, uint32_t first, void *out,
                             uint32_t count);

sg_status sg_prim_set_texture(sg_scene *s, sg_prim p, sg_texture t); /* SG_NULL_TEXTURE clears */
sg_status sg_prim_get_type(sg_scene *s, sg_prim p, sg_prim_type *type);
/* The current context cache key; a new one after every change. */
sg_status sg_prim_get_key(sg_scene *s, sg_prim p, uint64_t *key);

/* Box of the positions (primitive's frame). */
sg_status sg_prim_get_bounds(sg_scene *s, sg_prim p, float min[3], float max[3]);

#ifdef __cplusplus
}
#endif
#endif
