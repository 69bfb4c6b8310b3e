/*
 * sg/texture.h — 2D RGBA8 textures.
 *
 * A texture has two context cache keys, as in OpenRM: an identity key
 * (new when the texture is created: each pipe makes a new GL texture
 * object) and a data key (new when its texels or parameters change: each
 * pipe re-uploads into its existing texture object).
 */
#ifndef SG_TEXTURE_H
#define SG_TEXTURE_H

#include "sg/prim.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sg_filter { SG_FILTER_NEAREST = 0, SG_FILTER_LINEAR } sg_filter;
typedef enum sg_wrap { SG_WRAP_REPEAT = 0, SG_WRAP_CLAMP } sg_wrap;

typedef struct sg_texture_params {
	sg_filter min_filter, mag_filter;
	sg_wrap wrap_s, wrap_t;
	int mipmap; /* 1: build mipmaps; min filtering then uses them */
} sg_texture_params;

/* texels: width*height RGBA8, rows bottom-up (OpenGL's order). */
sg_status sg_texture_create(sg_scene *s, int width, int height, const void *texels, sg_data_mode mode,
                            sg_free_fn free_fn, void *free_arg, sg_texture *out);
sg_status sg_texture_destroy(sg_scene *s, sg_texture t);
sg_status sg_texture_set_image(sg_scene *s, sg_texture t, int width, int height, const void *texels,
                               sg_data_mode mode, sg_free_fn free_fn, void *free_arg);
sg_status sg_texture_set_params(sg_scene *s, sg_texture t, const sg_texture_params *params);
sg_status sg_texture_get_params(sg_scene *s, sg_texture t, sg_texture_params *out);
sg_status sg_texture_get_size(sg_scene *s, sg_texture t, int *width, int *height);
sg_status sg_texture_get_keys(sg_scene *s, sg_texture t, uint64_t *identity_key, uint64_t *data_key);

#ifdef __cplusplus
}
#endif
#endif
