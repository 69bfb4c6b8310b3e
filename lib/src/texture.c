/*
 * texture.c — textures: identity key at creation, data key on each change.
 */
#include <stdlib.h>

#include "write.h"

#define SGI_TEX_MAX_DIM 16384

static int params_ok(const sg_texture_params *p)
{
	return (unsigned)p->min_filter <= SG_FILTER_LINEAR && (unsigned)p->mag_filter <= SG_FILTER_LINEAR &&
	       (unsigned)p->wrap_s <= SG_WRAP_CLAMP && (unsigned)p->wrap_t <= SG_WRAP_CLAMP &&
	       (p->mipmap == 0 || p->mipmap == 1);
}

static sg_status make_blob(int w, int h, const void *texels, sg_data_mode mode, sg_free_fn fn, void *arg,
                           const char *caller, struct sgi_blob **out)
{
	if (w < 1 || h < 1 || w > SGI_TEX_MAX_DIM || h > SGI_TEX_MAX_DIM || !texels ||
	    (mode != SG_COPY && mode != SG_BORROW)) {
		if (mode == SG_BORROW && texels && fn)
			fn((void *)texels, arg);
		return sgi_err(SG_EINVAL, "%s: size must be 1..%d, texels non-NULL, mode COPY or BORROW", caller,
		              SGI_TEX_MAX_DIM);
	}
	*out = mode == SG_COPY ? sgi_blob_copy(texels, (uint32_t)(w * h), 4)
	                       : sgi_blob_borrow(texels, (uint32_t)(w * h), 4, fn, arg);
	if (!*out) {
		if (mode == SG_BORROW && fn)
			fn((void *)texels, arg);
		return sgi_err(SG_ENOMEM, "%s", caller);
	}
	return SG_OK;
}

static sg_status do_create(struct sgi_txn *tx, int w, int h, struct sgi_blob *b, sg_texture *out)
{
	uint32_t idx;
	struct sgi_ver *v;
	sg_status st = sgi_w_create(tx, SGI_K_TEX, &idx, &v);
	if (st)
		return sgi_err(st, "sg_texture_create%s", st == SG_EFULL ? ": texture pool is full" : "");
	SGI_TEX(v)->width = w;
	SGI_TEX(v)->height = h;
	SGI_TEX(v)->texels = sgi_blob_ref(b); /* its own reference: see sg_texture_create */
	SGI_TEX(v)->params.min_filter = SGI_TEX(v)->params.mag_filter = SG_FILTER_LINEAR;
	out->id = sgi_w_handle(tx, SGI_K_TEX, idx);
	return SG_OK;
}

static sg_status create_call(sg_scene *s, int w, int h, struct sgi_blob *b, sg_texture *out)
{
	SGI_WRITER(s, do_create(tx, w, h, b, out));
}

sg_status sg_texture_create(sg_scene *s, int width, int height, const void *texels, sg_data_mode mode,
                            sg_free_fn free_fn, void *free_arg, sg_texture *out)
{
	struct sgi_blob *b;
	sg_status st;
	if (!out) {
		if (mode == SG_BORROW && texels && free_fn)
			free_fn((void *)texels, free_arg);
		return sgi_err(SG_EINVAL, "sg_texture_create: out is NULL");
	}
	if ((st = make_blob(width, height, texels, mode, free_fn, free_arg, "sg_texture_create", &b)))
		return st;
	st = create_call(s, width, height, b, out);
	/* Our reference goes whatever happened: the version took its own if
	 * it got that far.  Dropping it only on failure unref'd twice when the
	 * body succeeded and the implicit commit then failed (its abort had
	 * freed the version's reference already). */
	sgi_blob_unref(b);
	return st;
}

static sg_status do_destroy(struct sgi_txn *tx, sg_texture t)
{
	uint32_t idx;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_TEX, t.id, "sg_texture_destroy", &idx)))
		return st;
	if ((st = sgi_w_kill(tx, SGI_K_TEX, idx)))
		return sgi_err(st, "sg_texture_destroy");
	return SG_OK;
}

sg_status sg_texture_destroy(sg_scene *s, sg_texture t) { SGI_WRITER(s, do_destroy(tx, t)); }

static sg_status do_set_image(struct sgi_txn *tx, sg_texture t, int w, int h, struct sgi_blob *b)
{
	uint32_t idx;
	struct sgi_tex_ver *e;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_TEX, t.id, "sg_texture_set_image", &idx)))
		return st;
	if (!(e = SGI_TEX(sgi_w_edit(tx, SGI_K_TEX, idx))))
		return sgi_err(SG_ENOMEM, "sg_texture_set_image");
	sgi_blob_unref(e->texels);
	e->texels = sgi_blob_ref(b); /* its own reference: see sg_texture_create */
	e->width = w;
	e->height = h;
	sgi_w_flag(tx, SGI_K_TEX, idx, SGI_CH_DATA);
	return SG_OK;
}

static sg_status set_image_call(sg_scene *s, sg_texture t, int w, int h, struct sgi_blob *b)
{
	SGI_WRITER(s, do_set_image(tx, t, w, h, b));
}

sg_status sg_texture_set_image(sg_scene *s, sg_texture t, int width, int height, const void *texels,
                               sg_data_mode mode, sg_free_fn free_fn, void *free_arg)
{
	struct sgi_blob *b;
	sg_status st;
	if ((st = make_blob(width, height, texels, mode, free_fn, free_arg, "sg_texture_set_image", &b)))
		return st;
	st = set_image_call(s, t, width, height, b);
	sgi_blob_unref(b); /* as in sg_texture_create */
	return st;
}

static sg_status do_set_params(struct sgi_txn *tx, sg_texture t, const sg_texture_params *p)
{
	uint32_t idx;
	struct sgi_tex_ver *e;
	sg_status st;
	if ((st = sgi_w_check(tx, SGI_K_TEX, t.id, "sg_texture_set_params", &idx)))
		return st;
	if (!(e = SGI_TEX(sgi_w_edit(tx, SGI_K_TEX, idx))))
		return sgi_err(SG_ENOMEM, "sg_texture_set_params");
	e->params = *p;
	sgi_w_flag(tx, SGI_K_TEX, idx, SGI_CH_DATA);
	return SG_OK;
}

sg_status sg_texture_set_params(sg_scene *s, sg_texture t, const sg_texture_params *p)
{
	if (!p || !params_ok(p))
		return sgi_err(SG_EINVAL, "sg_texture_set_params: params NULL or out of range");
	SGI_WRITER(s, do_set_params(tx, t, p));
}

#define TEX_READER(s, t, fn, ...)                                           \
	do {                                                                \
		struct sgi_rd rd;                                            \
		const struct sgi_ver *v_;                                    \
		sg_status st_ = sgi_r_enter((s), (fn), &rd);                 \
		if (st_)                                                    \
			return st_;                                         \
		if (!(st_ = sgi_r_get(&rd, SGI_K_TEX, (t).id, (fn), &v_))) {  \
			const struct sgi_tex_ver *tv = SGI_CTEX(v_);             \
			__VA_ARGS__;                                        \
		}                                                           \
		sgi_r_leave(&rd);                                            \
		return st_;                                                 \
	} while (0)

sg_status sg_texture_get_params(sg_scene *s, sg_texture t, sg_texture_params *out)
{
	if (!out)
		return sgi_err(SG_EINVAL, "sg_texture_get_params: out is NULL");
	TEX_READER(s, t, "sg_texture_get_params", *out = tv->params);
}

sg_status sg_texture_get_size(sg_scene *s, sg_texture t, int *w, int *h)
{
	if (!w || !h)
		return sgi_err(SG_EINVAL, "sg_texture_get_size: NULL argument");
	TEX_READER(s, t, "sg_texture_get_size", {
		*w = tv->width;
		*h = tv->height;
	});
}

sg_status sg_texture_get_keys(sg_scene *s, sg_texture t, uint64_t *id_key, uint64_t *data_key)
{
	if (!id_key || !data_key)
		return sgi_err(SG_EINVAL, "sg_texture_get_keys: NULL argument");
	TEX_READER(s, t, "sg_texture_get_keys", {
		*id_key = tv->key_id;
		*data_key = tv->key_data;
	});
}
