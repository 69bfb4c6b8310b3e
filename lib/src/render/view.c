/*
 * view.c — the view stage (paper 5): traverses the graph from a root with
 * the pipe's camera and emits what it finds visible into a sink (view.h):
 * draw lists, the serial executor or the picker.  No GL call is made here.
 *
 * Per node: accumulate the transform, cull the bounding sphere against
 * the frustum (a subtree found wholly inside is not tested again; one found
 * outside costs one test), choose LOD and switch children, apply traversal
 * masks, run view callbacks, then emit the node's primitives into the
 * opaque, transparent (sorted later, back to front) or 2D list of the
 * current stereo channel.  The whole traversal runs inside one reader
 * section and sees one snapshot; the list's pin keeps that snapshot's
 * versions alive after the section ends.
 *
 * The sink's hooks are looked up once: per emitted entry the traversal
 * tests a flag (exec) and lists it inline; only the serial executor's
 * entries and the picker's primitives take an indirect call.
 */
#include <cglm/cglm.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "props_intern.h"
#include "render.h"
#include "slab.h" /* the arena's stride: prefetch_children guesses by it */

#define SGI_VIEW_MAX_DEPTH 1024

/* Four floats, for the frustum test's plane-parallel arithmetic (GCC and
 * Clang vectors: SSE here, whatever the target has elsewhere). */
typedef float sgi_v4f __attribute__((vector_size(16)));
typedef int32_t sgi_v4i __attribute__((vector_size(16)));

/* Any lane of a comparison's result set: two 8-byte halves or'ed, where
 * or'ing the four lanes took each out on its own (callgrind: 5-8 more
 * instructions a test). */
static inline int any_v4i(sgi_v4i m)
{
	uint64_t h[2];
	memcpy(h, &m, sizeof h);
	return (h[0] | h[1]) != 0;
}

struct camera {
	mat4 view;      /* camera frame -> eye */
	mat4 proj;
	vec4 planes[6]; /* camera frame, inward normals */
	/* The same planes by component, two groups of four: planes 0-3, then
	 * 4-5 and two that everything is inside. */
	sgi_v4f px[2], py[2], pz[2], pw[2];
	float eye[3];   /* camera frame */
	float tan_half, ortho_h; /* for LOD by pixels */
	int ortho;
	uint32_t proj_idx;
	mat4 pv;        /* proj * view (picking) */
};

struct vctx {
	struct sg_pipe *p;
	struct sgi_dlist *d;
	struct sgi_dl_chan *ch;
	sg_scene *s;
	uint64_t snap;
	int chan;                 /* 0 mono/left, 1 right */
	uint32_t chan_bit;
	uint32_t last_props[2];   /* last props emitted to opaque / overlay */
	const struct sgi_node_ver *last_pend[2]; /* and whose were set over them */
	uint32_t last_mat[2];
	/* The opaque list's SGI_OP_LEAF_BASE and SGI_OP_LEAF_PRIM now
	 * (UINT32_MAX: none yet in this channel).  A slot is enough for the
	 * primitive: at one snapshot it names one version and its texture. */
	uint32_t base_mat, base_props, base_slot;
	struct sgi_view_sink *sink;
	int exec;                 /* sink->entry: opaque entries go to it, not the list */
	int picking;              /* sink->prim: primitives go to it, nothing is drawn */
	const struct sgi_params *lights; /* lights in effect (NULL: default) */
	uint32_t lights_mat;
	int oom;
	/* The primitive the last leaf drew (most leaves share a few): its
	 * version and texture at snap, read once while leaves repeat it.
	 * Exact, as the snapshot is one for the whole traversal; pv NULL:
	 * nothing to draw (gone, dead, no positions).  UINT32_MAX: none yet. */
	uint32_t leaf_prim;
	const struct sgi_prim_ver *leaf_pv;
	const struct sgi_tex_ver *leaf_tex;
};

/*
 * Composition under the non-finite rule (bounds.c): cglm's float product,
 * which is what frames always drew, and only when that overflowed the
 * product again in double, saturated.  The check is four or sixteen
 * compares on the hot path; the double product alone cost the view stage
 * 9% per leaf (measured, sgbench --plain 10k leaves).
 */
static inline int finite_n(const float *v, int n)
{
	int i, ok = 1;
	for (i = 0; i < n; i++)
		ok &= v[i] - v[i] == 0; /* false for inf and NaN */
	return ok;
}

/* Inlined with its check in one vector compare: out of line it cost a
 * translated leaf 31 instructions a call (callgrind, 10k leaves). */
static inline __attribute__((always_inline)) void mulv_sat(const vec4 *m, const float *v, float *out)
{
	sgi_v4f r;
	sgi_v4i bad;
	glm_mat4_mulv((vec4 *)m, (float *)v, (float *)&r);
	bad = r - r != 0; /* true for inf and NaN */
	if (!any_v4i(bad))
		memcpy(out, &r, sizeof r);
	else
		sgi_mat4_mulv_sat((const float *)m, v, out);
}

static inline void mul_sat(const vec4 *a, const vec4 *b, vec4 *out)
{
	mat4 r;
	glm_mat4_mul((vec4 *)a, (vec4 *)b, r);
	if (finite_n((const float *)r, 16))
		glm_mat4_copy(r, out);
	else
		sgi_mat4_mul_sat((const float *)a, (const float *)b, (float *)out);
}

struct level {
	mat4 model;            /* node frame -> camera frame */
	mat4 mv;               /* node frame -> eye */
	float scale;           /* max axis scale of model */
	int rigid;             /* model keeps lengths: no renormalizing */
	uint32_t mask;
	uint32_t props;        /* index of effective props, or their base if pend */
	const struct sgi_node_ver *pend; /* a node whose props go over props, not merged yet */
	uint32_t mat;          /* modelview index, UINT32_MAX until emitted */
	int xlate;             /* model and mv are up's but for their last column */
	vec4 t;                /* xlate: the translation over up's, w 1 (GL makes the column) */
	struct level *up;      /* the level that holds xlate's other columns */
	int inside;            /* wholly inside the frustum */
	int overlay;           /* drawn in the 2D pass */
	int has_cam;
	const struct camera *cam;
};

static const sg_props default_props = {
	.set = SG_PROP_ALL,
	.ambient = {0.2f, 0.2f, 0.2f, 1},
	.diffuse = {0.8f, 0.8f, 0.8f, 1},
	.specular = {0, 0, 0, 1},
	.emission = {0, 0, 0, 1},
	.shininess = 0,
	.opacity = 1,
	.line_width = 1,
	.point_size = 1,
	.shading = SG_SHADE_SMOOTH,
	.lighting = 1,
};

/* ------------------------------------------------------------- arenas */
/* Out of line (a new matrix is about once per group), so that
 * level_matrix stays small enough to be inlined into the leaf paths: with
 * this inlined it was not, and the view stage ran 1.2% more instructions
 * (callgrind, sgbench --plain 10k leaves). */
static uint32_t add_matrix(struct vctx *v, const float *m)
{
	uint32_t i = sgi_dl_add_matrix(v->d, m);
	if (i == UINT32_MAX)
		v->oom = 1;
	return i;
}

static uint32_t add_props(struct vctx *v, const sg_props *pr)
{
	uint32_t i = sgi_dl_new_props(v->d);
	if (i == UINT32_MAX)
		v->oom = 1;
	else
		v->d->props[i] = *pr;
	return i;
}

/* Where the next k entries of l go: the list, or tmp (room for k) in
 * the serial executor's opaque pass (done() hands them to it); NULL without
 * memory. */
static inline struct sgi_dl_entry *entry_slots(struct vctx *v, struct sgi_dl_vec *l, uint32_t k,
                                              struct sgi_dl_entry *tmp)
{
	struct sgi_dl_entry *e;
	if (v->exec && l == &v->ch->opaque)
		return tmp;
	if (!(e = sgi_dl_push(l, k)))
		v->oom = 1;
	return e;
}

static inline void done(struct vctx *v, struct sgi_dl_entry *e, struct sgi_dl_entry *tmp)
{
	if (e == tmp)
		v->sink->entry(v->sink, v->d, tmp);
}

/* After entry e of a draw's run: the next one's place (the list's next,
 * or tmp again once the executor has taken e). */
static inline struct sgi_dl_entry *next_slot(struct vctx *v, struct sgi_dl_entry *e, struct sgi_dl_entry *tmp,
                                             int one)
{
	if (!one)
		return e + 1;
	done(v, e, tmp);
	return e;
}

static inline void emit(struct vctx *v, struct sgi_dl_vec *l, uint32_t op, uint32_t value, const void *data,
                        const void *aux)
{
	struct sgi_dl_entry tmp, *e = entry_slots(v, l, 1, &tmp);
	if (!e)
		return;
	e->op = op;
	e->value = value;
	e->data = data;
	e->aux = aux;
	done(v, e, &tmp);
}

/* A render callback may leave GL in any state (sg/params.h): the draws
 * after it set their props and matrix again, whatever the last ones were
 * (the executor, for its part, forgets what GL has: stage.c). */
static void emit_callback(struct vctx *v, int overlay, uint32_t idx, const struct sgi_node_ver *n, int post)
{
	int k = overlay != 0;
	emit(v, k ? &v->ch->overlay : &v->ch->opaque, SGI_OP_CALLBACK, idx, n, post ? (const void *)1 : NULL);
	v->last_props[k] = UINT32_MAX;
	v->last_pend[k] = NULL;
	v->last_mat[k] = UINT32_MAX;
}

/* ------------------------------------------------------------- camera */
static void setup_camera(struct vctx *v, const sg_camera3d *c, struct camera *cam)
{
	const sg_pipe_config *cf = &v->p->cfg;
	float dw = (float)cf->display_width, dh = (float)cf->display_height;
	float aspect = c->aspect > 0 ? c->aspect : dw / dh;
	float n = c->znear, f = c->zfar, l, r, b, t, shift = 0, eyeoff = 0;
	float x0, x1, y0, y1;
	vec3 eye, at, up;
	mat4 pv;
	glm_vec3_copy((float *)c->eye, eye);
	glm_vec3_copy((float *)c->at, at);
	glm_vec3_copy((float *)c->up, up);
	glm_lookat(eye, at, up, cam->view);
	if (v->d->nchan == 2 && c->eye_sep > 0) {
		/* Off-axis stereo: each eye moves half the separation along the
		 * camera's right and its frustum shifts so that the planes meet at
		 * the focal distance (zero parallax). */
		float focal = c->focal > 0 ? c->focal : glm_vec3_distance(eye, at);
		eyeoff = (v->chan == 0 ? -0.5f : 0.5f) * c->eye_sep;
		shift = -eyeoff * n / focal;
		{
			mat4 tr;
			glm_translate_make(tr, (vec3){-eyeoff, 0, 0});
			glm_mat4_mul(tr, cam->view, cam->view);
		}
	}
	cam->ortho = c->projection == SG_ORTHOGRAPHIC;
	if (cam->ortho) {
		t = 0.5f * c->ortho_height;
		r = t * aspect;
		shift = 0;
	} else {
		t = n * tanf(glm_rad(c->fovy_deg) * 0.5f);
		r = t * aspect;
	}
	l = -r + shift;
	r = r + shift;
	b = -t;
	/* The tile's part of the display's frustum (GL's y goes up). */
	x0 = (float)cf->tile_x / dw;
	x1 = (float)(cf->tile_x + cf->width) / dw;
	y0 = (dh - (float)(cf->tile_y + cf->height)) / dh;
	y1 = (dh - (float)cf->tile_y) / dh;
	{
		float L = l + (r - l) * x0, R = l + (r - l) * x1, B = b + (t - b) * y0, T = b + (t - b) * y1;
		if (cam->ortho)
			glm_ortho(L, R, B, T, n, f, cam->proj);
		else
			glm_frustum(L, R, B, T, n, f, cam->proj);
	}
	glm_mat4_mul(cam->proj, cam->view, pv);
	glm_frustum_planes(pv, cam->planes);
	for (int k = 0; k < 8; k++) {
		int inb = k < 6;
		cam->px[k / 4][k % 4] = inb ? cam->planes[k][0] : 0;
		cam->py[k / 4][k % 4] = inb ? cam->planes[k][1] : 0;
		cam->pz[k / 4][k % 4] = inb ? cam->planes[k][2] : 0;
		cam->pw[k / 4][k % 4] = inb ? cam->planes[k][3] : FLT_MAX;
	}
	glm_mat4_copy(pv, cam->pv);
	{
		/* The eye in the camera frame (for LOD distances): the inverse view's
		 * translation. */
		mat4 inv;
		glm_mat4_inv(cam->view, inv);
		cam->eye[0] = inv[3][0];
		cam->eye[1] = inv[3][1];
		cam->eye[2] = inv[3][2];
	}
	cam->tan_half = tanf(glm_rad(c->fovy_deg) * 0.5f);
	cam->ortho_h = c->ortho_height;
	cam->proj_idx = add_matrix(v, (float *)cam->proj);
}

/* --------------------------------------------------------------- props */
/* A level's effective props as a list index: a node's pending props are
 * merged into the list the first time something needs the index (its
 * children's own props, a transparent draw); drawing needs only the
 * packed entry.  UINT32_MAX without memory. */
static __attribute__((noinline)) uint32_t level_props_merge(struct vctx *v, struct level *lv)
{
	struct sgi_dlist *d = v->d;
	uint32_t i;
	if ((i = sgi_dl_new_props(d)) == UINT32_MAX) {
		v->oom = 1;
		return UINT32_MAX;
	}
	sgi_props_unpack(&d->props[i], &d->props[lv->props], (const unsigned char *)&lv->pend->props->p);
	lv->props = i;
	lv->pend = NULL;
	return lv->props;
}

/* Inline: every leaf with props of its own asks, and only its first
 * sibling finds something to merge. */
static inline uint32_t level_props(struct vctx *v, struct level *lv)
{
	return lv->pend ? level_props_merge(v, lv) : lv->props;
}

/* ------------------------------------------------------------ emitting */
static inline uint32_t level_matrix(struct vctx *v, struct level *lv, int overlay)
{
	if (lv->mat == UINT32_MAX)
		lv->mat = add_matrix(v, overlay ? (float *)lv->model : (float *)lv->mv);
	return lv->mat;
}

/* Does the modelview change lengths (so that GL must renormalize normals)? */
static int scales(const struct level *lv) { return !lv->rigid; }

/* A primitive's texture, if it has a live one. */
static const struct sgi_tex_ver *prim_tex(struct vctx *v, const struct sgi_prim_ver *pv)
{
	const struct sgi_ver *tv;
	if (!pv->tex)
		return NULL;
	tv = sgi_read_ver(v->s, SGI_K_TEX, pv->tex - 1, v->snap);
	return tv && !tv->dead && tv->gen == pv->tex_gen ? SGI_CTEX(tv) : NULL;
}

/* The opacity of props (index), with pend's over them if pend. */
static float draw_opacity(const struct vctx *v, uint32_t props, const struct sgi_node_ver *pend)
{
	return pend && (pend->psets & SGI_PSETS_OPACITY) ? pend->props->opacity : v->d->props[props].opacity;
}

/* One draw of the opaque (k 0) or 2D (k 1) pass: the props (index props,
 * with pend's over them if pend) and the modelview (matrix mat, or, with
 * col, mat translated by col) where they change, then the draw.
 * The entries are counted first and pushed at once: one growth check, one
 * count update for the draw's three or four entries (the emit path was a
 * quarter of the view stage's instructions per leaf, callgrind).  The
 * serial executor's opaque entries go one by one through tmp instead. */
static inline __attribute__((always_inline)) void emit_draw(struct vctx *v, int k, uint32_t props,
                                                            const struct sgi_node_ver *pend, uint32_t mat,
                                                            const float *col, int scaled, uint32_t slot,
                                                            const struct sgi_prim_ver *pv,
                                                            const struct sgi_tex_ver *tex)
{
	struct sgi_dl_vec *l = k ? &v->ch->overlay : &v->ch->opaque;
	int new_props = v->last_props[k] != props || v->last_pend[k] != pend;
	int new_mat = col || v->last_mat[k] != mat;
	struct sgi_dl_entry tmp, *e;
	int one = v->exec && !k; /* each entry to the executor as it is made */
	if (!one) {
		if (!(e = sgi_dl_push(l, (uint32_t)new_props + (uint32_t)new_mat + 1))) {
			v->oom = 1;
			return;
		}
	} else {
		e = &tmp;
	}
	if (new_props) {
		/* The node's own fields by address: the view stage does not
		 * read its interned block (internal.h); copying them here cost
		 * a line per leaf. */
		e->op = pend ? SGI_OP_PROPS_SET : SGI_OP_PROPS;
		e->value = props;
		e->data = pend ? &pend->props->p : NULL;
		e->aux = NULL;
		e = next_slot(v, e, &tmp, one);
		v->last_props[k] = props;
		v->last_pend[k] = pend;
	}
	if (col) {
		e->op = SGI_OP_XLATE;
		e->value = mat | (scaled ? SGI_DL_SCALES : 0);
		memcpy(e->col, col, sizeof e->col);
		v->last_mat[k] = UINT32_MAX;
	} else if (new_mat) {
		e->op = SGI_OP_MATRIX;
		e->value = mat;
		e->data = NULL;
		e->aux = scaled ? (const void *)1 : NULL;
		v->last_mat[k] = mat;
	}
	if (new_mat)
		e = next_slot(v, e, &tmp, one);
	v->d->draws++;
	e->op = SGI_OP_DRAW;
	e->value = slot;
	e->data = pv;
	e->aux = tex;
	if (one)
		done(v, e, &tmp);
}

/* A translated leaf's opaque draw (col: its translation over matrix mat,
 * w 1): one SGI_OP_LEAF, after what of its base, primitive
 * and props changed.  Most leaves of a group share all three, so the
 * common leaf costs the list 24 bytes and the entries before it are
 * shared by its siblings. */
static inline __attribute__((always_inline)) void emit_leaf(struct vctx *v, uint32_t props,
                                                            const struct sgi_node_ver *pend, uint32_t mat,
                                                            const float *col, int scaled, uint32_t slot,
                                                            const struct sgi_prim_ver *pv,
                                                            const struct sgi_tex_ver *tex)
{
	struct sgi_dl_vec *l = &v->ch->opaque;
	int new_props = v->last_props[0] != props || v->last_pend[0] != pend;
	int set_props = new_props && !pend; /* an SGI_OP_PROPS entry; with pend the leaf sets them */
	uint32_t bm = mat | (scaled ? SGI_DL_SCALES : 0);
	int new_base = v->base_mat != bm || (new_props && pend && v->base_props != props);
	int new_prim = v->base_slot != slot;
	struct sgi_dl_entry tmp, *e;
	int one = v->exec; /* each entry to the executor as it is made */
	if (!one) {
		if (!(e = sgi_dl_push(l, (uint32_t)set_props + (uint32_t)new_base + (uint32_t)new_prim + 1))) {
			v->oom = 1;
			return;
		}
	} else {
		e = &tmp;
	}
	if (set_props) {
		e->op = SGI_OP_PROPS;
		e->value = props;
		e->data = e->aux = NULL;
		e = next_slot(v, e, &tmp, one);
	}
	if (new_base) {
		e->op = SGI_OP_LEAF_BASE;
		e->value = bm;
		e->base = props;
		v->base_mat = bm;
		v->base_props = props;
		e = next_slot(v, e, &tmp, one);
	}
	if (new_prim) {
		e->op = SGI_OP_LEAF_PRIM;
		e->value = slot;
		e->data = pv;
		e->aux = tex;
		v->base_slot = slot;
		e = next_slot(v, e, &tmp, one);
	}
	v->last_props[0] = props;
	v->last_pend[0] = pend;
	v->last_mat[0] = UINT32_MAX; /* GL's modelview: the executor's to know */
	v->d->draws++;
	e->op = SGI_OP_LEAF;
	e->x = col[0];
	e->yz[0] = col[1];
	e->yz[1] = col[2];
	e->pset = new_props && pend ? &pend->props->p : NULL;
	if (one)
		done(v, e, &tmp);
}

static void emit_prim(struct vctx *v, struct level *lv, uint32_t slot, const struct sgi_prim_ver *pv, int overlay)
{
	const struct sgi_tex_ver *tex;
	float opacity = draw_opacity(v, lv->props, lv->pend);
	uint32_t m;
	if (!pv->a[SG_ATTR_POSITION])
		return; /* nothing to draw yet */
	tex = prim_tex(v, pv);
	if (!overlay && opacity < 1.0f) {
		struct sgi_dl_chan *ch = v->ch;
		struct sgi_dl_sorted *t;
		vec4 c = {0, 0, 0, 1}, e;
		if (sgi_dl_grow((void **)&ch->trans, &ch->captrans, ch->ntrans + 1, sizeof *ch->trans)) {
			v->oom = 1;
			return;
		}
		if (!pv->box.empty) {
			int i;
			for (i = 0; i < 3; i++)
				c[i] = 0.5f * (pv->box.min[i] + pv->box.max[i]);
		}
		if ((m = level_matrix(v, lv, 0)) == UINT32_MAX || level_props(v, lv) == UINT32_MAX)
			return;
		v->d->draws++;
		glm_mat4_mulv(lv->mv, c, e);
		t = &ch->trans[ch->ntrans++];
		t->depth = e[2]; /* eye looks down -z: more negative is farther */
		t->matrix = m;
		t->props = lv->props;
		t->slot = slot;
		t->prim = pv;
		t->tex = tex;
		t->lights = v->lights;
		t->normalize = scales(lv);
		t->lights_mat = v->lights_mat;
		return;
	}
	if (lv->xlate && lv->mat == UINT32_MAX) {
		/* The parent's matrix once for all its translated children, and
		 * each child's own translation. */
		if ((m = level_matrix(v, lv->up, overlay)) == UINT32_MAX)
			return;
		emit_draw(v, overlay, lv->props, lv->pend, m, lv->t, scales(lv), slot, pv, tex);
	} else {
		if ((m = level_matrix(v, lv, overlay)) == UINT32_MAX)
			return;
		emit_draw(v, overlay, lv->props, lv->pend, m, NULL, scales(lv), slot, pv, tex);
	}
}

/* Child to draw of a switch or LOD node; -1 for none, -2 for all. */
static int choose(struct vctx *v, const struct sgi_node_ver *n, uint32_t idx, struct level *lv)
{
	const struct sgi_node_ext *x = sgi_node_ext(n); /* switch and LOD nodes only */
	if (n->kind == SG_NODE_SWITCH) {
		if (x->switch_cb) {
			sg_view_info info = {(const float *)lv->mv, lv->cam ? (const float *)lv->cam->proj : NULL, v->chan,
			                     v->d->frame};
			return x->switch_cb((sg_node){sgi_handle_make(idx, n->v.gen)}, &info, x->switch_user);
		}
		return x->switch_index;
	}
	if (n->kind == SG_NODE_LOD && lv->cam) {
		vec4 c = {0, 0, 0, 1}, w;
		float d, size, r = sgi_node_sphere(n, c) * lv->scale;
		int i;
		glm_mat4_mulv(lv->model, c, w);
		d = glm_vec3_distance(w, (float *)lv->cam->eye);
		if (n->lod_mode == SG_LOD_DISTANCE) {
			for (i = 0; i < x->lod_count; i++)
				if (d < x->lod[i])
					return i;
			return -1;
		}
		size = lv->cam->ortho ? 2 * r / lv->cam->ortho_h * (float)v->p->cfg.display_height
		       : d > 0        ? r / (d * lv->cam->tan_half) * (float)v->p->cfg.display_height
		                      : 1e30f;
		for (i = 0; i < x->lod_count; i++)
			if (size >= x->lod[i])
				return i;
		return -1;
	}
	return -2;
}

/* A sphere (centre w in the camera frame, radius r) against the frustum:
 * -1 wholly outside some plane, 1 wholly inside all, 0 across.  All six
 * distances at once and no branch per plane: which plane decides varies
 * from leaf to leaf, and a mispredicted branch costs more than the sums. */
static inline int sphere_test(const struct camera *cam, const float *w, float r)
{
	sgi_v4f x = {w[0], w[0], w[0], w[0]}, y = {w[1], w[1], w[1], w[1]}, z = {w[2], w[2], w[2], w[2]};
	sgi_v4f d0 = cam->px[0] * x + cam->py[0] * y + cam->pz[0] * z + cam->pw[0];
	sgi_v4f d1 = cam->px[1] * x + cam->py[1] * y + cam->pz[1] * z + cam->pw[1];
	sgi_v4f lo = {-r, -r, -r, -r}, hi = {r, r, r, r};
	sgi_v4i out = (d0 < lo) | (d1 < lo), across = (d0 < hi) | (d1 < hi);
	if (any_v4i(out))
		return -1;
	return !any_v4i(across);
}

static float max_scale(mat4 m, int *rigid)
{
	float a = glm_vec3_norm2(m[0]), b = glm_vec3_norm2(m[1]), c = glm_vec3_norm2(m[2]);
	*rigid = fabsf(a - 1) < 1e-4f && fabsf(b - 1) < 1e-4f && fabsf(c - 1) < 1e-4f;
	return sqrtf(a > b ? (a > c ? a : c) : (b > c ? b : c));
}

static void visit(struct vctx *v, uint32_t idx, struct level *parent, int depth);

/* The traversal is bound by memory, not arithmetic: after a render stage
 * llvmpipe's buffers have evicted the scene, and a leaf is a chain of
 * dependent loads (node head -> node version -> its prim's head -> prim
 * version).  Walking that chain for one child at a time queues its misses;
 * walking it one link at a time for all the siblings together overlaps
 * them, so that a group of siblings pays about one chain's latency.  Only
 * heads are followed (the snapshot's version is nearly always the head);
 * everything read here is published and kept alive by the reader section,
 * and a wrong guess costs only a useless prefetch. */
#define SGI_VIEW_PREFETCH 16
#define SGI_VIEW_AHEAD 8 /* versions guessed ahead, a fan-out's worth (16: no better) */
static void prefetch_children(struct vctx *v, const uint32_t *ids, uint32_t c, int cull)
{
	const struct sgi_node_ver *h[SGI_VIEW_PREFETCH];
	struct sgi_pool *np = &v->s->pools[SGI_K_NODE], *pp = &v->s->pools[SGI_K_PRIM];
	uint32_t i, n = c < SGI_VIEW_PREFETCH ? c : SGI_VIEW_PREFETCH;
	uint32_t nn = atomic_load_explicit(&np->nslots, memory_order_acquire);
	uint32_t pn = atomic_load_explicit(&pp->nslots, memory_order_acquire);
	for (i = 0; i < n; i++) {
		const char *x = ids[i] < nn ? (const char *)atomic_load_explicit(sgi_pool_head(np, ids[i]),
		                                                                 memory_order_acquire)
		                            : NULL;
		h[i] = (const struct sgi_node_ver *)x;
		if (x) {
			/* The lines visit() reads (sgi_node_ver): a plain leaf
			 * reads line 0 alone, and line 1 (its bounds) where it
			 * needs culling. */
			__builtin_prefetch(x);
			if (cull)
				__builtin_prefetch(x + offsetof(struct sgi_node_ver, bmin));
		}
	}
	/* Guessed: the lines after these siblings' last version, the next
	 * group's versions, and its heads.  The arena carves versions in the
	 * order they are made (slab.c), and a scene made in order — loaded,
	 * imported, built group by group — puts its next group's versions
	 * there: in the benchmark scene 87% of leaves lie 128 bytes after the
	 * leaf visited before them.  Its real address is three dependent
	 * misses away (the sibling's version, its list, its heads: prefetching
	 * along that chain was tried and did not help, docs/renderer.md); the
	 * guess costs nine prefetches a group when wrong, and saved 2-3 ns a
	 * leaf at 1M leaves when right (renderer.md). */
	if (n && h[n - 1]) {
		uintptr_t a = (uintptr_t)h[n - 1];
		uint32_t nx = ids[n - 1] + (uint32_t)(64 / sizeof(struct sgi_ver *)); /* the heads' next line */
		for (i = 1; i <= SGI_VIEW_AHEAD; i++)
			__builtin_prefetch((const void *)(a + i * SGI_SLAB_BLOCK));
		if (nx < nn && nx / SGI_SLOT_BLOCK == ids[n - 1] / SGI_SLOT_BLOCK)
			__builtin_prefetch(sgi_pool_head(np, nx));
	}
	for (i = 0; i < n; i++) {
		const struct sgi_ver *x;
		const struct sgi_ids *k;
		/* A tombstone's fields are not the object's: skip it. */
		if (h[i] && h[i]->v.dead)
			h[i] = NULL;
		if (h[i] && h[i]->xlate != (SGI_XLATE | SGI_XLATE_LEAF)) {
			/* Any other node reads line 1: its children,
			 * parameters and block pointer. */
			if (!cull)
				__builtin_prefetch((const char *)h[i] + offsetof(struct sgi_node_ver, children));
		}
		/* A plain leaf has none, and line 1 stays unread. */
		k = h[i] && h[i]->xlate != (SGI_XLATE | SGI_XLATE_LEAF) ? h[i]->children : NULL;
		if (k) {
			/* A group's own child list: its header and first 8
			 * ids (a fan-out-8 leaf whole), without waiting on the
			 * header's count to know where the ids end. */
			__builtin_prefetch(k);
			__builtin_prefetch(sgi_ids_leaf(k) + 7);
		}
		if (!h[i] || h[i]->nprim != 1 || h[i]->prim0 >= pn || h[i]->prim0 == v->leaf_prim)
			continue; /* (the last leaf's primitive is read already) */
		x = atomic_load_explicit(sgi_pool_head(pp, h[i]->prim0), memory_order_acquire);
		if (x)
			__builtin_prefetch(x);
	}
	/* A node that does more than translate reads its matrix from its
	 * block, whose address is in the line prefetched above: here the
	 * siblings wait on those lines together, where their visits would
	 * wait one by one (a block is immutable while a published version
	 * holds it, internal.h). */
	for (i = 0; i < n; i++)
		if (h[i] && !h[i]->xlate && !h[i]->identity && h[i]->ext)
			__builtin_prefetch(h[i]->ext->local);
}

/*
 * The leaf most scenes are made of — a translation over one primitive, no
 * children, parameters or callbacks, drawn opaque in the 3D passes — drawn
 * here without a level of its own: visit() would copy two matrices and set
 * up a level, a callback record and a child loop for it, about twice what
 * emitting the draw costs.  The same arithmetic as visit() (the same calls
 * on the same operands), so the same culling and the same list.  Returns
 * 0, having changed nothing that matters, for any other node; visit()
 * takes those.
 */
static int visit_leaf(struct vctx *v, uint32_t idx, struct level *parent)
{
	const struct sgi_ver *ver = sgi_read_ver(v->s, SGI_K_NODE, idx, v->snap), *pver;
	const struct sgi_node_ver *n, *pend;
	const struct sgi_prim_ver *pv;
	uint32_t mask, passes, props, m;
	vec4 t;
	if (!ver || ver->dead)
		return 0;
	n = SGI_CNODE(ver);
	if (n->xlate != (SGI_XLATE | SGI_XLATE_LEAF))
		return 0;
	mask = parent->mask & n->mask;
	passes = mask & v->p->cfg.passes & SG_PASS_ALL;
	if (!(mask & v->chan_bit) || !passes)
		return 1; /* not drawn here, as visit() finds */
	if (passes == SG_PASS_2D)
		return 0;
	memcpy(t, n->col, sizeof t);
	if (parent->cam && !parent->inside && !n->empty) {
		mat4 model;
		vec4 c4 = {0, 0, 0, 1}, w;
		float r = sgi_node_sphere(n, c4);
		memcpy(model, parent->model, sizeof model);
		mulv_sat(parent->model, t, model[3]);
		glm_mat4_mulv(model, c4, w);
		if (sphere_test(parent->cam, w, r * parent->scale) < 0) {
			v->d->culled++;
			return 1;
		}
	}
	if (n->psets) {
		if ((props = level_props(v, parent)) == UINT32_MAX)
			return 1;
		pend = n;
	} else {
		props = parent->props;
		pend = parent->pend;
	}
	if (draw_opacity(v, props, pend) < 1.0f)
		return 0; /* the transparent pass wants the whole matrix */
	if (n->prim0 != v->leaf_prim) {
		pver = sgi_read_ver(v->s, SGI_K_PRIM, n->prim0, v->snap);
		pv = pver && !pver->dead ? SGI_CPRIM(pver) : NULL;
		v->leaf_prim = n->prim0;
		v->leaf_pv = pv && pv->a[SG_ATTR_POSITION] ? pv : NULL;
		v->leaf_tex = v->leaf_pv ? prim_tex(v, pv) : NULL;
	}
	if (!(pv = v->leaf_pv))
		return 1;
	if ((m = level_matrix(v, parent, 0)) == UINT32_MAX)
		return 1;
	emit_leaf(v, props, pend, m, t, scales(parent), n->prim0, pv, v->leaf_tex);
	return 1;
}

static void visit_prim(struct vctx *v, struct level *lv, const struct sgi_node_ver *n, uint32_t idx, int overlay,
                       uint32_t pi)
{
	const struct sgi_ver *pv = sgi_read_ver(v->s, SGI_K_PRIM, pi, v->snap);
	if (!pv || pv->dead)
		return;
	if (!v->picking) {
		emit_prim(v, lv, pi, SGI_CPRIM(pv), overlay);
	} else if (lv->cam && !overlay) {
		struct sgi_view_prim vp = {(const float *)lv->model, (const float *)lv->cam->pv, idx, n->v.gen, pi,
		                          SGI_CPRIM(pv)};
		v->sink->prim(v->sink, &vp);
	}
}

/* A node of more than 32 primitives: its list leaf by leaf. */
static __attribute__((noinline)) void visit_prim_runs(struct vctx *v, struct level *lv, const struct sgi_node_ver *n,
                                                      uint32_t idx, int overlay)
{
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	uint32_t i;
	sgi_ids_it_init(&it, n->prims);
	while ((l = sgi_ids_it_next(&it)))
		for (i = 0; i < l->n; i++)
			visit_prim(v, lv, n, idx, overlay, sgi_ids_leaf(l)[i]);
}

static void visit_run(struct vctx *v, const uint32_t *ids, uint32_t c, struct level *lv, int depth)
{
	uint32_t i;
	/* What would send every child to visit() anyway, once per run. */
	int leaves = !v->picking && !lv->overlay && depth + 1 < SGI_VIEW_MAX_DEPTH;
	prefetch_children(v, ids, c, lv->cam && !lv->inside);
	for (i = 0; i < c; i++)
		if (!leaves || !visit_leaf(v, ids[i], lv))
			visit(v, ids[i], lv, depth + 1);
}

/* A list of more than one leaf (over 32 children): leaf by leaf, each a
 * contiguous run.  Apart, so that the common group's frame stays small. */
static __attribute__((noinline)) void visit_runs(struct vctx *v, const struct sgi_ids *t, struct level *lv, int depth)
{
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	sgi_ids_it_init(&it, t);
	while ((l = sgi_ids_it_next(&it)))
		visit_run(v, sgi_ids_leaf(l), l->n, lv, depth);
}

static void visit_children(struct vctx *v, const struct sgi_node_ver *n, uint32_t idx, struct level *lv,
                           int depth)
{
	const struct sgi_ids *t = n->children;
	int pick = choose(v, n, idx, lv);
	if (pick == -1 || !t)
		return;
	if (pick >= 0) {
		if ((uint32_t)pick < t->total)
			visit(v, sgi_ids_at(t, (uint32_t)pick), lv, depth + 1);
		return;
	}
	if (!t->level)
		visit_run(v, sgi_ids_leaf(t), t->n, lv, depth);
	else
		visit_runs(v, t, lv, depth);
}

/* A level's transform: its camera's, the parent's, or the parent's with the
 * node's local transform (a translation: only the last column). */
static inline void level_transform(struct vctx *v, const struct sgi_node_ver *n, struct level *parent,
                                   struct level *lv, struct camera *cam)
{
	int overlay = lv->overlay;
	if (n->params && (n->params->has & SGI_HAS_CAM3D) && !overlay) {
		setup_camera(v, &n->params->cam3d, cam);
		lv->cam = cam;
		lv->has_cam = 1;
		lv->inside = 0;
		float tmp[16];
		memcpy(lv->model, sgi_node_local(n, tmp), sizeof lv->model);
		emit(v, &v->ch->opaque, SGI_OP_PROJECTION, cam->proj_idx, NULL, NULL);
		v->ch->proj = cam->proj_idx;
		v->last_mat[0] = UINT32_MAX;
	} else if (n->identity) {
		memcpy(lv->model, parent->model, sizeof lv->model);
		memcpy(lv->mv, parent->mv, sizeof lv->mv);
		lv->scale = parent->scale;
		lv->rigid = parent->rigid;
		lv->mat = parent->overlay == overlay ? parent->mat : UINT32_MAX;
		lv->xlate = parent->xlate && parent->overlay == overlay;
		lv->up = parent->up;
		if (lv->xlate)
			memcpy(lv->t, parent->t, sizeof lv->t);
	} else if (n->xlate) {
		/* A translation (most leaves): only the last column changes, and
		 * lengths are the parent's.  The column is col (xlate means its
		 * w is 1), copied whole: built from three floats and a 1, t was
		 * two 8-byte stores read back as one 16-byte load, which store
		 * forwarding cannot serve (a stall perf put at 11% of visit; the
		 * misses on the children's versions hide most of it). */
		vec4 t;
		memcpy(t, n->col, sizeof t);
		memcpy(lv->model, parent->model, sizeof lv->model);
		memcpy(lv->mv, parent->mv, sizeof lv->mv);
		mulv_sat(parent->model, t, lv->model[3]);
		mulv_sat(parent->mv, t, lv->mv[3]);
		memcpy(lv->t, t, sizeof lv->t);
		lv->scale = parent->scale;
		lv->rigid = parent->rigid;
		lv->xlate = parent->overlay == overlay;
		lv->up = parent;
	} else {
		/* mv = view * model = parent's mv * local (a node that does
		 * more than translate has a block, which holds it). */
		mat4 local;
		float tmp[16];
		memcpy(local, sgi_node_local(n, tmp), sizeof local);
		mul_sat(parent->model, local, lv->model);
		mul_sat(parent->mv, local, lv->mv);
		lv->scale = max_scale(lv->model, &lv->rigid);
	}
	if (lv->has_cam) {
		mul_sat(lv->cam->view, lv->model, lv->mv);
		lv->scale = max_scale(lv->model, &lv->rigid);
	}
}

/* Hierarchical culling on the bounding sphere, in the camera frame: 0 if
 * the subtree is outside (counted), else 1, lv->inside set. */
static inline int level_cull(struct vctx *v, const struct sgi_node_ver *n, struct level *lv)
{
	if (lv->cam && !lv->inside && !lv->overlay && !n->empty) {
		vec4 c4 = {0, 0, 0, 1}, w;
		float r = sgi_node_sphere(n, c4) * lv->scale;
		int in;
		glm_mat4_mulv(lv->model, c4, w);
		if ((in = sphere_test(lv->cam, w, r)) < 0) {
			v->d->culled++;
			return 0;
		}
		lv->inside = in;
	}
	return 1;
}

/* What a node's parameters set for its subtree: lights, fog, clip planes. */
enum { SET_LIGHTS = 1, SET_FOG = 2, SET_CLIP = 4 };

static int params_begin(struct vctx *v, const struct sgi_node_ver *n, struct level *lv)
{
	const struct sgi_params *pa = n->params;
	int set = 0;
	if (!pa || lv->overlay)
		return 0;
	if (pa->has & SGI_HAS_LIGHTS) {
		v->lights = pa;
		v->lights_mat = level_matrix(v, lv, 0);
		emit(v, &v->ch->opaque, SGI_OP_LIGHTS, v->lights_mat, pa, NULL);
		set |= SET_LIGHTS;
	}
	if (pa->has & SGI_HAS_FOG) {
		emit(v, &v->ch->opaque, SGI_OP_FOG, 0, pa, NULL);
		set |= SET_FOG;
	}
	if (pa->has & SGI_HAS_CLIP) {
		emit(v, &v->ch->opaque, SGI_OP_CLIP, level_matrix(v, lv, 0), pa, NULL);
		set |= SET_CLIP;
	}
	return set;
}

/* Lights, fog and clip planes end with the subtree: back to what was in
 * effect above it. */
static void params_end(struct vctx *v, int set, const struct sgi_params *lights, uint32_t lights_mat)
{
	if (set & SET_LIGHTS) {
		v->lights = lights;
		v->lights_mat = lights_mat;
		if (lights)
			emit(v, &v->ch->opaque, SGI_OP_LIGHTS, lights_mat, lights, NULL);
		else
			emit(v, &v->ch->opaque, SGI_OP_LIGHTS_OFF, 0, NULL, NULL);
	}
	if (set & SET_FOG)
		emit(v, &v->ch->opaque, SGI_OP_FOG, 0, NULL, NULL);
	if (set & SET_CLIP)
		emit(v, &v->ch->opaque, SGI_OP_CLIP, 0, NULL, NULL);
}

static void visit(struct vctx *v, uint32_t idx, struct level *parent, int depth)
{
	const struct sgi_ver *ver = sgi_read_ver(v->s, SGI_K_NODE, idx, v->snap);
	const struct sgi_node_ver *n;
	struct level lv;
	struct camera cam;
	uint32_t passes, i, c;
	const uint32_t *prims;
	int overlay, set, more;
	const struct sgi_params *saved_lights = v->lights;
	uint32_t saved_lights_mat = v->lights_mat;
	sg_view_info info;
	if (!ver || ver->dead)
		return;
	if (depth >= SGI_VIEW_MAX_DEPTH) {
		v->d->errors++;
		return;
	}
	n = SGI_CNODE(ver);
	lv.mask = parent->mask & n->mask;
	passes = lv.mask & v->p->cfg.passes & SG_PASS_ALL;
	if (!(lv.mask & v->chan_bit) || !passes)
		return;
	overlay = passes == SG_PASS_2D;
	lv.overlay = overlay;
	lv.cam = parent->cam;
	lv.inside = parent->inside;
	lv.has_cam = 0;
	lv.props = parent->props;
	lv.pend = parent->pend;
	lv.mat = UINT32_MAX;
	lv.xlate = 0;
	lv.up = NULL;
	level_transform(v, n, parent, &lv, &cam);
	if (!level_cull(v, n, &lv))
		return;

	info.modelview = (const float *)lv.mv;
	info.projection = lv.cam ? (const float *)lv.cam->proj : NULL;
	info.channel = v->chan;
	info.frame = v->d->frame;
	/* has_cb: n->ext is set (sgi_node_seal). */
	if (n->has_cb && n->ext->view_pre &&
	    n->ext->view_pre((sg_node){sgi_handle_make(idx, n->v.gen)}, &info, n->ext->view_user) == SG_CB_PRUNE)
		return;

	if (n->psets) {
		/* Over the parent's effective props, merged once for all its
		 * children that set their own. */
		if ((lv.props = level_props(v, parent)) == UINT32_MAX)
			return;
		lv.pend = n;
	}
	set = params_begin(v, n, &lv);
	if (n->has_cb && n->ext->render_pre && !v->picking)
		emit_callback(v, overlay, idx, n, 0);

	prims = sgi_node_prims(n, &c, &more);
	if (more)
		visit_prim_runs(v, &lv, n, idx, overlay);
	for (i = 0; i < c; i++)
		visit_prim(v, &lv, n, idx, overlay, prims[i]);
	visit_children(v, n, idx, &lv, depth);

	if (n->has_cb && n->ext->render_post && !v->picking)
		emit_callback(v, overlay, idx, n, 1);
	params_end(v, set, saved_lights, saved_lights_mat);
	if (n->has_cb && n->ext->view_post)
		n->ext->view_post((sg_node){sgi_handle_make(idx, n->v.gen)}, &info, n->ext->view_user);
}

/* A channel's top level: identity, default mask and props, no camera. */
static void top_level(struct level *top)
{
	memset(top, 0, sizeof *top);
	glm_mat4_identity(top->model);
	glm_mat4_identity(top->mv);
	top->scale = 1;
	top->rigid = 1;
	top->mask = SG_MASK_DEFAULT;
	top->mat = UINT32_MAX;
}

/* Channel c's traversal from the root (version rv, slot ridx). */
static void view_channel(struct vctx *v, const struct sgi_ver *rv, uint32_t ridx, int c)
{
	struct sgi_dlist *d = v->d;
	struct sgi_dl_chan *ch = &d->ch[c];
	const struct sgi_params *pa = SGI_CNODE(rv)->params;
	sg_camera2d c2 = {0, 1, 0, 1};
	struct level top;
	mat4 o;
	v->chan = c;
	v->ch = ch;
	v->chan_bit = d->nchan == 1 ? SG_CHANNEL_BOTH : c == 0 ? SG_CHANNEL_LEFT : SG_CHANNEL_RIGHT;
	v->last_props[0] = v->last_props[1] = UINT32_MAX;
	v->last_pend[0] = v->last_pend[1] = NULL;
	v->last_mat[0] = v->last_mat[1] = UINT32_MAX;
	v->base_mat = v->base_props = v->base_slot = UINT32_MAX;
	v->lights = NULL;
	v->lights_mat = 0;
	top_level(&top);
	/* The 2D projection: the root's 2D camera, else the unit square. */
	if (pa && (pa->has & SGI_HAS_CAM2D))
		c2 = pa->cam2d;
	glm_ortho(c2.xmin, c2.xmax, c2.ymin, c2.ymax, -1, 1, o);
	ch->proj2d = add_matrix(v, (float *)o);
	if (v->sink->channel_begin)
		v->sink->channel_begin(v->sink, d, c);
	visit(v, ridx, &top, 0);
	sgi_dl_sort_trans(ch);
	if (v->sink->channel_end)
		v->sink->channel_end(v->sink, d, c);
}

void sgi_view_stage(struct sg_pipe *p, struct sgi_dlist *d, sg_node root, struct sgi_view_sink *k)
{
	sg_scene *s = p->s;
	struct vctx v;
	uint64_t t0 = sgi_now_ns();
	uint32_t ridx = sgi_handle_idx(root.id);
	const struct sgi_ver *rv;
	int c;

	sgi_dlist_reset(d);
	d->nchan = k->mono || p->cfg.stereo == SG_STEREO_MONO ? 1 : 2;
	memcpy(d->clear, p->cfg.clear, sizeof d->clear);
	memset(&v, 0, sizeof v);
	v.p = p;
	v.d = d;
	v.s = s;
	v.sink = k;
	v.exec = k->entry != NULL;
	v.picking = k->prim != NULL;
	v.leaf_prim = UINT32_MAX;
	/* Under an exclusive frame section (pipe.c) the caller's thread holds
	 * the reader section and no writer can commit until the frame ends: take
	 * its snapshot, not a section of our own (a second shared lock from this
	 * thread could queue behind a waiting writer and deadlock). */
	v.snap = p->frame_locked ? p->frame_snap : sgi_core_read_begin(s);
	/* A wall draws every tile from one snapshot, older than ours perhaps:
	 * the wall holds a pin on it until this frame has its own (wall.c). */
	if (d->want)
		v.snap = d->want;
	d->seq = v.snap;
	/* Inside the section: see reclaim.c for why the reclaimer sees it. */
	if (d->pin >= 0)
		sgi_pin_set(s, d->pin, v.snap);

	if (add_props(&v, &default_props) == UINT32_MAX) /* index 0, which every level starts from */
		goto out;
	rv = sgi_read_ver(s, SGI_K_NODE, ridx, v.snap);
	if (!root.id || !rv || rv->dead || rv->gen != sgi_handle_gen(root.id)) {
		d->status = SG_ESTALE;
		goto out;
	}
	if (SGI_CNODE(rv)->params && (SGI_CNODE(rv)->params->has & SGI_HAS_BG))
		memcpy(d->clear, SGI_CNODE(rv)->params->background, sizeof d->clear);
	for (c = 0; c < d->nchan; c++)
		view_channel(&v, rv, ridx, c);
out:
	if (!p->frame_locked)
		sgi_core_read_end(s);
	if (v.oom)
		d->status = SG_ENOMEM;
	d->view_ns = sgi_now_ns() - t0;
}
