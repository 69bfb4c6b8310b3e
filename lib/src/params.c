/*
 * params.c — scene parameters, render properties and callbacks on nodes.
 *
 * Parameters live in one shared block per node version (struct sgi_params);
 * changing one copies the block, so versions stay immutable.
 */
#include <math.h>
#include <stdlib.h>

#include "props_intern.h"
#include "write.h"

void sgi_params_unref(struct sgi_params *p);

/* The node's writable parameters (a private copy), or NULL with *st set.
 * The pointer is the result, not an out-parameter: gcc -O3 cannot see that
 * sgi_err() never answers SG_OK, and took the out-parameter for unset. */
static struct sgi_params *edit_params(struct sgi_txn *tx, sg_node n, const char *fn, sg_status *st)
{
	uint32_t idx;
	struct sgi_node_ver *e;
	struct sgi_params *np;
	if ((*st = sgi_w_check(tx, SGI_K_NODE, n.id, fn, &idx)) || (*st = sgi_w_lockcheck(tx, idx, fn)))
		return NULL;
	if (!(e = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, idx))) || !(np = sgi_malloc(sizeof *np))) {
		*st = sgi_err(SG_ENOMEM, "%s", fn);
		return NULL;
	}
	if (e->params)
		memcpy(np, e->params, sizeof *np);
	else
		memset(np, 0, sizeof *np);
	atomic_init(&np->refs, 1);
	sgi_params_unref(e->params);
	e->params = np;
	*st = SG_OK;
	return np;
}

#define PARAM_SETTER(s, n, fn, ...)                                         \
	SGI_WRITER_BODY(s, {                                                 \
		struct sgi_params *p = edit_params(tx, (n), (fn), &st_);     \
		if (p) {                                                    \
			__VA_ARGS__;                                        \
		}                                                           \
	})

static int finite_n(const float *v, int n)
{
	int i;
	for (i = 0; i < n; i++)
		if (!isfinite(v[i]))
			return 0;
	return 1;
}

sg_status sg_node_set_camera3d(sg_scene *s, sg_node n, const sg_camera3d *c)
{
	if (c) {
		float d[3] = {c->at[0] - c->eye[0], c->at[1] - c->eye[1], c->at[2] - c->eye[2]};
		if (!finite_n(c->eye, 3) || !finite_n(c->at, 3) || !finite_n(c->up, 3) ||
		    (c->projection != SG_PERSPECTIVE && c->projection != SG_ORTHOGRAPHIC) || !(c->znear > 0) ||
		    !(c->zfar > c->znear) || !isfinite(c->zfar) || d[0] * d[0] + d[1] * d[1] + d[2] * d[2] == 0 ||
		    (c->projection == SG_PERSPECTIVE && !(c->fovy_deg > 0 && c->fovy_deg < 180)) ||
		    (c->projection == SG_ORTHOGRAPHIC && !(c->ortho_height > 0)) || !(c->aspect >= 0) ||
		    !(c->eye_sep >= 0) || !(c->focal >= 0) ||
		    /* Range tests alone let +inf through; every float must be finite. */
		    !isfinite(c->fovy_deg) || !isfinite(c->ortho_height) || !isfinite(c->aspect) ||
		    !isfinite(c->eye_sep) || !isfinite(c->focal))
			return sgi_err(SG_EINVAL, "sg_node_set_camera3d: camera is malformed");
	}
	PARAM_SETTER(s, n, "sg_node_set_camera3d", {
		if (c) {
			p->cam3d = *c;
			p->has |= SGI_HAS_CAM3D;
		} else
			p->has &= ~(uint32_t)SGI_HAS_CAM3D;
	});
}

sg_status sg_node_get_camera3d(sg_scene *s, sg_node n, sg_camera3d *out)
{
	struct sgi_rd rd;
	const struct sgi_ver *v;
	sg_status st;
	if (!out)
		return sgi_err(SG_EINVAL, "sg_node_get_camera3d: out is NULL");
	if ((st = sgi_r_enter(s, "sg_node_get_camera3d", &rd)))
		return st;
	if (!(st = sgi_r_get(&rd, SGI_K_NODE, n.id, "sg_node_get_camera3d", &v))) {
		const struct sgi_params *p = SGI_CNODE(v)->params;
		if (p && (p->has & SGI_HAS_CAM3D))
			*out = p->cam3d;
		else
			st = sgi_err(SG_ENOENT, "sg_node_get_camera3d: node has no 3D camera");
	}
	sgi_r_leave(&rd);
	return st;
}

sg_status sg_node_set_camera2d(sg_scene *s, sg_node n, const sg_camera2d *c)
{
	if (c && (!finite_n(&c->xmin, 4) || !(c->xmax > c->xmin) || !(c->ymax > c->ymin)))
		return sgi_err(SG_EINVAL, "sg_node_set_camera2d: camera is malformed");
	PARAM_SETTER(s, n, "sg_node_set_camera2d", {
		if (c) {
			p->cam2d = *c;
			p->has |= SGI_HAS_CAM2D;
		} else
			p->has &= ~(uint32_t)SGI_HAS_CAM2D;
	});
}

sg_status sg_node_set_light(sg_scene *s, sg_node n, int index, const sg_light *l)
{
	if (index < 0 || index >= SG_MAX_LIGHTS)
		return sgi_err(SG_EINVAL, "sg_node_set_light: index %d out of 0..%d", index, SG_MAX_LIGHTS - 1);
	/* Every float of the light, colours and spot/attenuation terms included:
	 * a NaN there would reach GL unchecked. */
	if (l && (l->type < SG_LIGHT_DIRECTIONAL || l->type > SG_LIGHT_SPOT || !finite_n(l->position, 3) ||
	          !finite_n(l->direction, 3) || !finite_n(l->ambient, 4) || !finite_n(l->diffuse, 4) ||
	          !finite_n(l->specular, 4) || !isfinite(l->spot_cutoff_deg) || !isfinite(l->spot_exponent) ||
	          !finite_n(l->attenuation, 3)))
		return sgi_err(SG_EINVAL, "sg_node_set_light: light is malformed");
	PARAM_SETTER(s, n, "sg_node_set_light", {
		int i, any = 0;
		p->light_on[index] = l != NULL;
		if (l)
			p->lights[index] = *l;
		for (i = 0; i < SG_MAX_LIGHTS; i++)
			any |= p->light_on[i];
		p->has = any ? p->has | SGI_HAS_LIGHTS : p->has & ~(uint32_t)SGI_HAS_LIGHTS;
	});
}

sg_status sg_node_set_background(sg_scene *s, sg_node n, const float rgba[4])
{
	if (rgba && !finite_n(rgba, 4))
		return sgi_err(SG_EINVAL, "sg_node_set_background: colour not finite");
	PARAM_SETTER(s, n, "sg_node_set_background", {
		if (rgba) {
			memcpy(p->background, rgba, sizeof p->background);
			p->has |= SGI_HAS_BG;
		} else
			p->has &= ~(uint32_t)SGI_HAS_BG;
	});
}

sg_status sg_node_set_fog(sg_scene *s, sg_node n, const sg_fog *f)
{
	if (f && (f->mode < SG_FOG_LINEAR || f->mode > SG_FOG_EXP2 || !isfinite(f->start) || !isfinite(f->end) ||
	          !(f->density >= 0) || !isfinite(f->density) || !finite_n(f->color, 4)))
		return sgi_err(SG_EINVAL, "sg_node_set_fog: fog is malformed");
	PARAM_SETTER(s, n, "sg_node_set_fog", {
		if (f) {
			p->fog = *f;
			p->has |= SGI_HAS_FOG;
		} else
			p->has &= ~(uint32_t)SGI_HAS_FOG;
	});
}

sg_status sg_node_set_clip_plane(sg_scene *s, sg_node n, int index, const float plane[4])
{
	if (index < 0 || index >= SG_MAX_CLIP_PLANES || (plane && !finite_n(plane, 4)))
		return sgi_err(SG_EINVAL, "sg_node_set_clip_plane: bad index or plane");
	PARAM_SETTER(s, n, "sg_node_set_clip_plane", {
		int i, any = 0;
		p->clip_on[index] = plane != NULL;
		if (plane)
			memcpy(p->clip[index], plane, sizeof p->clip[index]);
		for (i = 0; i < SG_MAX_CLIP_PLANES; i++)
			any |= p->clip_on[i];
		p->has = any ? p->has | SGI_HAS_CLIP : p->has & ~(uint32_t)SGI_HAS_CLIP;
	});
}

/* ---------------------------------------------------------- properties */
sg_status sg_node_set_props(sg_scene *s, sg_node n, const sg_props *pr)
{
	uint32_t idx;
	if (pr && ((pr->set & ~(uint32_t)SG_PROP_ALL) ||
	           ((pr->set & SG_PROP_OPACITY) && !(pr->opacity >= 0 && pr->opacity <= 1)) ||
	           ((pr->set & SG_PROP_SHININESS) && !(pr->shininess >= 0 && pr->shininess <= 128)) ||
	           ((pr->set & SG_PROP_LINE_WIDTH) && !(pr->line_width > 0 && pr->line_width < 1e4f)) ||
	           ((pr->set & SG_PROP_POINT_SIZE) && !(pr->point_size > 0 && pr->point_size < 1e4f)) ||
	           ((pr->set & SG_PROP_SHADING) && pr->shading != SG_SHADE_SMOOTH && pr->shading != SG_SHADE_FLAT) ||
	           !finite_n(pr->ambient, 4) || !finite_n(pr->diffuse, 4) || !finite_n(pr->specular, 4) ||
	           !finite_n(pr->emission, 4)))
		return sgi_err(SG_EINVAL, "sg_node_set_props: properties out of range");
	SGI_WRITER_BODY(s, {
		struct sgi_node_ver *e;
		if (!(st_ = sgi_w_check(tx, SGI_K_NODE, n.id, "sg_node_set_props", &idx)) &&
		    !(st_ = sgi_w_lockcheck(tx, idx, "sg_node_set_props"))) {
			/* Interned first, so that a failure leaves the node as it was. */
			struct sgi_props_blk *b = pr && pr->set ? sgi_props_intern(pr) : NULL;
			if ((pr && pr->set && !b) || !(e = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, idx)))) {
				sgi_props_unref(b);
				st_ = sgi_err(SG_ENOMEM, "sg_node_set_props");
			} else {
				/* The clone holds its own reference, published ones theirs. */
				sgi_props_unref(e->props);
				e->props = b;
			}
		}
	});
}

sg_status sg_node_get_props(sg_scene *s, sg_node n, sg_props *out)
{
	struct sgi_rd rd;
	const struct sgi_ver *v;
	sg_status st;
	if (!out)
		return sgi_err(SG_EINVAL, "sg_node_get_props: out is NULL");
	if ((st = sgi_r_enter(s, "sg_node_get_props", &rd)))
		return st;
	if (!(st = sgi_r_get(&rd, SGI_K_NODE, n.id, "sg_node_get_props", &v)))
		sgi_props_load(SGI_CNODE(v)->props, out);
	sgi_r_leave(&rd);
	return st;
}

/* ----------------------------------------------------------- callbacks */
#define CB_SETTER(s, n, fn, ...)                                            \
	SGI_WRITER_BODY(s, {                                                 \
		uint32_t idx_;                                              \
		struct sgi_node_ver *e;                                      \
		struct sgi_node_ext *x;                                      \
		if (!(st_ = sgi_w_check(tx, SGI_K_NODE, (n).id, fn, &idx_)) && \
		    !(st_ = sgi_w_lockcheck(tx, idx_, fn))) {                \
			if (!(e = SGI_NODE(sgi_w_edit(tx, SGI_K_NODE, idx_))) ||  \
			    !(x = sgi_node_ext_mut(e)))                      \
				st_ = sgi_err(SG_ENOMEM, "%s", fn);          \
			else {                                              \
				__VA_ARGS__;                                \
			}                                                   \
		}                                                           \
	})

sg_status sg_node_set_view_callbacks(sg_scene *s, sg_node n, sg_view_cb_t pre, sg_view_cb_t post, void *user)
{
	CB_SETTER(s, n, "sg_node_set_view_callbacks", {
		x->view_pre = pre;
		x->view_post = post;
		x->view_user = user;
	});
}

sg_status sg_node_set_render_callbacks(sg_scene *s, sg_node n, sg_render_cb_t pre, sg_render_cb_t post,
                                       void *user)
{
	CB_SETTER(s, n, "sg_node_set_render_callbacks", {
		x->render_pre = pre;
		x->render_post = post;
		x->render_user = user;
	});
}

sg_status sg_node_set_switch_callback(sg_scene *s, sg_node n, sg_switch_cb_t cb, void *user)
{
	CB_SETTER(s, n, "sg_node_set_switch_callback", {
		x->switch_cb = cb;
		x->switch_user = user;
	});
}
