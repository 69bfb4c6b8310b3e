/**
 * @file
 * sg/texture.h — 2D RGBA8 textures.
 *
 * A texture has two context cache keys, as in OpenRM: an identity key
 * (new when the texture is created: each pipe makes a new GL texture
 * object) and a data key (new when its texels or parameters change: each
 * pipe re-uploads into its existing texture object).
 *
 * Every setter here is a writer call and every getter a getter, as
 * sg/txn.h defines them (threads, waits, common errors).  Texels are
 * copied or borrowed as a primitive's arrays are (sg/prim.h).
 */
#ifndef SG_TEXTURE_H
#define SG_TEXTURE_H

#include "sg/prim.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Texture filtering, as OpenGL's. */
typedef enum sg_filter {
	SG_FILTER_NEAREST = 0, /**< the nearest texel */
	SG_FILTER_LINEAR       /**< bilinear */
} sg_filter;
/** Texture coordinates outside 0..1, as OpenGL's. */
typedef enum sg_wrap {
	SG_WRAP_REPEAT = 0, /**< repeat the image */
	SG_WRAP_CLAMP       /**< clamp to the edge */
} sg_wrap;

/** How a texture is sampled (sg_texture_set_params); a new texture has
 * every field 0: nearest, repeat, no mipmaps. */
typedef struct sg_texture_params {
	sg_filter min_filter; /**< minification */
	sg_filter mag_filter; /**< magnification */
	sg_wrap wrap_s;       /**< along s */
	sg_wrap wrap_t;       /**< along t */
	int mipmap; /**< 1: build mipmaps; min filtering then uses them */
} sg_texture_params;

/**
 * Creates a texture of width x height texels (each 1..16384) into `*out`.
 * texels: width*height RGBA8, rows bottom-up (OpenGL's order), copied or
 * borrowed by `mode`; a borrowed buffer's free_fn is called also when the
 * call fails.  Writer call.
 *
 * Errors: SG_EINVAL (out or texels NULL, a size out of range, bad mode),
 * SG_EFULL (the texture pool is full).
 */
sg_status sg_texture_create(sg_scene *s, int width, int height, const void *texels, sg_data_mode mode,
                            sg_free_fn free_fn, void *free_arg, sg_texture *out);
/** Destroys a texture; primitives that use it draw untextured from then
 * on, frames drawing it keep it until they are done.  Writer call. */
sg_status sg_texture_destroy(sg_scene *s, sg_texture t);
/** Replaces the texels (and size) as sg_texture_create takes them; a new
 * data key.  Writer call.  Errors: as sg_texture_create's SG_EINVAL. */
sg_status sg_texture_set_image(sg_scene *s, sg_texture t, int width, int height, const void *texels,
                               sg_data_mode mode, sg_free_fn free_fn, void *free_arg);
/** Sets how the texture is sampled; a new data key.  Writer call.
 * Errors: SG_EINVAL (params NULL, a field out of range). */
sg_status sg_texture_set_params(sg_scene *s, sg_texture t, const sg_texture_params *params);
/** The texture's sampling parameters.  Getter.  Errors: SG_EINVAL (out NULL). */
sg_status sg_texture_get_params(sg_scene *s, sg_texture t, sg_texture_params *out);
/** The texture's size in texels.  Getter.  Errors: SG_EINVAL (a NULL argument). */
sg_status sg_texture_get_size(sg_scene *s, sg_texture t, int *width, int *height);
/** The texture's identity and data keys (see above).  Getter.
 * Errors: SG_EINVAL (a NULL argument). */
sg_status sg_texture_get_keys(sg_scene *s, sg_texture t, uint64_t *identity_key, uint64_t *data_key);

#ifdef __cplusplus
}
#endif
#endif
