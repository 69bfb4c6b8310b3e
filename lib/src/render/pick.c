/*
 * pick.c — ray picking against primitives (sg_pipe_pick): a sink of the
 * view stage (view.h).
 *
 * Picking is the view stage's own traversal — the same camera, culling,
 * masks, switch and LOD choices — with each primitive it would draw in the
 * 3D passes tested against the pixel's ray instead of listed.  It runs on a
 * scratch list (the pipe's lists may belong to a frame in flight) in the
 * caller's thread, inside one reader section.
 */
#include <cglm/cglm.h>
#include <float.h>
#include <stdlib.h>

#include "render.h"

/* Möller–Trumbore; t along d (d not normalized). */
static int ray_tri(const float o[3], const float d[3], const float *a, const float *b, const float *c, float *t)
{
	vec3 e1, e2, p, q, s;
	float det, inv, u, v;
	glm_vec3_sub((float *)b, (float *)a, e1);
	glm_vec3_sub((float *)c, (float *)a, e2);
	glm_vec3_cross((float *)d, e2, p);
	det = glm_vec3_dot(e1, p);
	if (fabsf(det) < 1e-12f)
		return 0;
	inv = 1.0f / det;
	glm_vec3_sub((float *)o, (float *)a, s);
	u = glm_vec3_dot(s, p) * inv;
	if (u < 0 || u > 1)
		return 0;
	glm_vec3_cross(s, e1, q);
	v = glm_vec3_dot((float *)d, q) * inv;
	if (v < 0 || u + v > 1)
		return 0;
	*t = glm_vec3_dot(e2, q) * inv;
	return *t >= 0 && *t <= 1; /* between the near and far planes */
}

static void add_hit(struct sgi_pick *pk, const sg_pick_hit *h)
{
	if (pk->n == pk->cap) {
		size_t nc = pk->cap ? 2 * pk->cap : 16;
		sg_pick_hit *nh = sgi_realloc(pk->hits, nc * sizeof *nh);
		if (!nh) {
			pk->oom = 1;
			return;
		}
		pk->hits = nh;
		pk->cap = nc;
	}
	pk->hits[pk->n++] = *h;
}

/* The pixel's centre, unprojected at the near and far planes of the camera
 * pv (proj * view): the ray in the camera frame.  Kept while the camera is. */
static void pick_ray(struct sgi_pick *pk, const float *proj_view)
{
	const sg_pipe_config *cf = &pk->p->cfg;
	mat4 pv, inv;
	vec4 a = {((float)pk->x + 0.5f) / (float)cf->width * 2 - 1, 1 - ((float)pk->y + 0.5f) / (float)cf->height * 2,
	          -1, 1},
	     b, pa, pb;
	if (pk->have_ray && !memcmp(pk->pv, proj_view, sizeof pk->pv))
		return;
	memcpy(pv, proj_view, sizeof pv);
	glm_vec4_copy(a, b);
	b[2] = 1;
	glm_mat4_inv(pv, inv);
	glm_mat4_mulv(inv, a, pa);
	glm_mat4_mulv(inv, b, pb);
	for (int k = 0; k < 3; k++) {
		pk->ray_o[k] = pa[k] / pa[3];
		pk->ray_d[k] = pb[k] / pb[3] - pk->ray_o[k];
	}
	memcpy(pk->pv, proj_view, sizeof pk->pv);
	pk->have_ray = 1;
}

/* The triangles of vp's primitive against the ray (the sink's prim hook). */
static void pick_prim(struct sgi_view_sink *k, const struct sgi_view_prim *vp)
{
	struct sgi_pick *pk = (struct sgi_pick *)k;
	const struct sgi_prim_ver *pv = vp->pv;
	const float *model = vp->model, *ray_o = pk->ray_o, *ray_d = pk->ray_d;
	const struct sgi_blob *pos = pv->a[SG_ATTR_POSITION], *ix = pv->a[SG_ATTR_INDEX];
	const float *P;
	mat4 m, inv;
	vec4 o4, d4, lo, ld;
	uint32_t ntri, i, nv;
	if (!pos)
		return;
	pick_ray(pk, vp->proj_view);
	glm_vec4_copy((vec4){ray_o[0], ray_o[1], ray_o[2], 1}, o4);
	glm_vec4_copy((vec4){ray_d[0], ray_d[1], ray_d[2], 0}, d4);
	P = pos->data;
	nv = pos->count;
	switch (pv->type) {
	case SG_TRIANGLES: ntri = nv / 3; break;
	case SG_TRIANGLE_STRIP: ntri = nv >= 3 ? nv - 2 : 0; break;
	case SG_QUADS: ntri = nv / 4 * 2; break;
	case SG_INDEXED_TRIANGLES: ntri = ix ? ix->count / 3 : 0; break;
	default: return; /* points and lines are not picked */
	}
	/* The ray into the primitive's frame: model^-1 (the hit's t is the
	 * same in both frames, the map being affine). */
	memcpy(m, model, sizeof m);
	glm_mat4_inv(m, inv);
	glm_mat4_mulv(inv, o4, lo);
	glm_mat4_mulv(inv, d4, ld);
	for (i = 0; i < ntri; i++) {
		uint32_t a, b, c;
		float t;
		switch (pv->type) {
		case SG_TRIANGLES: a = 3 * i; b = a + 1; c = a + 2; break;
		case SG_TRIANGLE_STRIP: a = i; b = i + 1; c = i + 2; break;
		case SG_QUADS: a = 4 * (i / 2); b = a + 1 + (i & 1); c = b + 1; break;
		default: {
			const uint32_t *id = ix->data;
			a = id[3 * i];
			b = id[3 * i + 1];
			c = id[3 * i + 2];
			if (a >= nv || b >= nv || c >= nv)
				return; /* malformed: the renderer skips it too */
		}
		}
		if (ray_tri(lo, ld, P + 3 * a, P + 3 * b, P + 3 * c, &t)) {
			sg_pick_hit h;
			vec4 w = {ray_o[0] + t * ray_d[0], ray_o[1] + t * ray_d[1], ray_o[2] + t * ray_d[2], 1}, clip;
			mat4 pvm;
			memcpy(pvm, vp->proj_view, sizeof pvm);
			glm_mat4_mulv(pvm, w, clip);
			h.node.id = sgi_handle_make(vp->node_slot, vp->node_gen);
			h.prim.id = sgi_handle_make(vp->prim_slot, pv->v.gen);
			h.triangle = i;
			h.depth = 0.5f * (clip[2] / clip[3]) + 0.5f;
			h.distance = t * glm_vec3_norm((float *)ray_d);
			memcpy(h.point, w, sizeof h.point);
			add_hit(pk, &h);
		}
	}
}

static int by_distance(const void *a, const void *b)
{
	float x = ((const sg_pick_hit *)a)->distance, y = ((const sg_pick_hit *)b)->distance;
	return x < y ? -1 : x > y;
}

static sg_status pick(sg_pipe *p, sg_node root, int x, int y, struct sgi_pick *pk, const char *fn)
{
	struct sgi_dlist d;
	sg_status st;
	memset(pk, 0, sizeof *pk); /* the callers free pk->hits on every path */
	if (!p)
		return sgi_err(SG_EINVAL, "%s: pipe is NULL", fn);
	if (!pthread_equal(pthread_self(), p->owner))
		return sgi_err(SG_ETHREAD, "%s: pipe used from a thread other than its creator", fn);
	if (p->in_frame)
		return sgi_err(SG_ESTATE, "%s: a frame is begun and not waited for", fn);
	if (sgi_self()->txn)
		return sgi_err(SG_ESTATE, "%s: inside a transaction", fn);
	if (x < 0 || y < 0 || x >= p->cfg.width || y >= p->cfg.height)
		return sgi_err(SG_EINVAL, "%s: pixel (%d, %d) outside the pipe's %dx%d image", fn, x, y, p->cfg.width,
		              p->cfg.height);
	pk->sink.prim = pick_prim;
	pk->sink.mono = 1;
	pk->p = p;
	pk->x = x;
	pk->y = y;
	memset(&d, 0, sizeof d);
	d.pin = -1; /* the reader section keeps what it reads alive: no frame outlives it */
	sgi_view_stage(p, &d, root, &pk->sink);
	if (d.status == SG_ESTALE)
		st = sgi_err(SG_ESTALE, "%s: root node is stale or invalid", fn);
	else if (d.status != SG_OK || pk->oom)
		st = sgi_err(SG_ENOMEM, "%s: out of memory", fn);
	else
		st = SG_OK;
	sgi_dlist_free(&d);
	if (st == SG_OK && pk->n > 1)
		qsort(pk->hits, pk->n, sizeof *pk->hits, by_distance);
	return st;
}

sg_status sg_pipe_pick(sg_pipe *p, sg_node root, int x, int y, sg_pick_hit *hit)
{
	struct sgi_pick pk;
	sg_status st;
	if (!hit)
		return sgi_err(SG_EINVAL, "sg_pipe_pick: hit is NULL");
	if ((st = pick(p, root, x, y, &pk, "sg_pipe_pick")) == SG_OK) {
		if (pk.n)
			*hit = pk.hits[0];
		else
			st = sgi_err(SG_ENOENT, "sg_pipe_pick: nothing under pixel (%d, %d)", x, y);
	}
	sgi_free(pk.hits);
	return st;
}

sg_status sg_pipe_pick_all(sg_pipe *p, sg_node root, int x, int y, sg_pick_hit *out, size_t cap, size_t *count)
{
	struct sgi_pick pk;
	sg_status st;
	if (!count || (cap && !out))
		return sgi_err(SG_EINVAL, "sg_pipe_pick_all: count is NULL, or out is NULL with cap > 0");
	if ((st = pick(p, root, x, y, &pk, "sg_pipe_pick_all")) == SG_OK) {
		if (pk.n && cap) /* hits is NULL when nothing was hit */
			memcpy(out, pk.hits, (pk.n < cap ? pk.n : cap) * sizeof *out);
		*count = pk.n;
	}
	sgi_free(pk.hits);
	return st;
}
