/*
 * bounds.c — boxes and the composition of a node's local transform, on cglm.
 *
 * The non-finite rule: inputs are refused when not finite (SG_EINVAL at
 * each setter); everything derived from them — a node's local matrix,
 * the matrices composed down the graph, bounds up to the root — saturates
 * at +-FLT_MAX instead of becoming inf or NaN.  Finite inputs can still
 * overflow float (a scale of 3e38 under a rotation; FLT_MAX on a diagonal
 * under a scale of 2), and refusing them would need every path above a
 * node checked at each write.  So products are taken in double, where
 * the product of two floats and a sum of four cannot overflow, and then
 * clamped: the result is always finite and is exact whenever it fits.
 */
#include <cglm/cglm.h>
#include <float.h>

#include "internal.h"

void sgi_box_add_point(struct sgi_box *b, const float p[3])
{
	int i;
	for (i = 0; i < 3; i++) {
		if (p[i] < b->min[i])
			b->min[i] = p[i];
		if (p[i] > b->max[i])
			b->max[i] = p[i];
	}
	b->empty = 0;
}

void sgi_box_add_box(struct sgi_box *b, const struct sgi_box *o)
{
	if (o->empty)
		return;
	sgi_box_add_point(b, o->min);
	sgi_box_add_point(b, o->max);
}

static float sat(double v)
{
	return v > FLT_MAX ? FLT_MAX : v < -FLT_MAX ? -FLT_MAX : v == v ? (float)v : 0.0f;
}

void sgi_mat4_mul_sat(const float *a, const float *b, float *out)
{
	float r[16];
	int i, j;
	for (j = 0; j < 4; j++)
		for (i = 0; i < 4; i++)
			r[4 * j + i] = sat((double)a[i] * b[4 * j] + (double)a[4 + i] * b[4 * j + 1] +
			                   (double)a[8 + i] * b[4 * j + 2] + (double)a[12 + i] * b[4 * j + 3]);
	memcpy(out, r, sizeof r);
}

void sgi_mat4_mulv_sat(const float *m, const float *v, float *out)
{
	float r[4];
	int i;
	for (i = 0; i < 4; i++)
		r[i] = sat((double)m[i] * v[0] + (double)m[4 + i] * v[1] + (double)m[8 + i] * v[2] + (double)m[12 + i] * v[3]);
	memcpy(out, r, sizeof r);
}

/* The box of o's corners under m (Arvo's method, as glm_aabb_transform),
 * in double and saturated. */
void sgi_box_add_transformed(struct sgi_box *b, const struct sgi_box *o, const float m[16])
{
	float lo[3], hi[3];
	int i, j;
	if (o->empty)
		return;
	for (i = 0; i < 3; i++) {
		double l = m[12 + i], h = m[12 + i];
		for (j = 0; j < 3; j++) {
			double e = (double)m[4 * j + i] * o->min[j], f = (double)m[4 * j + i] * o->max[j];
			l += e < f ? e : f;
			h += e < f ? f : e;
		}
		lo[i] = sat(l);
		hi[i] = sat(h);
	}
	sgi_box_add_point(b, lo);
	sgi_box_add_point(b, hi);
}

/* The block is writable here: every caller made it so (sgi_node_ext_mut)
 * before changing a factor, and without one t is the translation alone,
 * which col holds whole. */
static void compose_done(struct sgi_node_ver *n, mat4 t)
{
	mat4 id = GLM_MAT4_IDENTITY_INIT;
	if (n->ext)
		memcpy(n->ext->local, t, sizeof n->ext->local);
	memcpy(n->col, t[3], sizeof n->col);
	n->identity = memcmp(t, id, sizeof id) == 0;
}

void sgi_node_compose_local(struct sgi_node_ver *n)
{
	mat4 t, r, m;
	versor q;
	mat4 s = GLM_MAT4_IDENTITY_INIT;
	const struct sgi_node_ext *x = sgi_node_ext(n);
	vec3 tr;
	/* No block: every other factor is the identity, so local is T alone
	 * and its last column is the translation (internal.h). */
	memcpy(tr, n->ext ? x->t : n->col, sizeof tr);
	if (!n->ext) {
		/* T itself: the setter takes finite translations only, and for
		 * those each entry of the products below is one exact term, so
		 * they give T bit for bit, but that their sums make a -0 +0
		 * (so does + 0 here).  A translation is most edits, and the
		 * two products in double were a twentieth of the commit that
		 * moves one child (perf).  col can hold nothing but T. */
		vec3 z = {tr[0] + 0.0f, tr[1] + 0.0f, tr[2] + 0.0f};
		glm_translate_make(t, z);
		compose_done(n, t);
		return;
	}
	glm_translate_make(t, tr);
	glm_vec4_copy((float *)x->r, q);
	glm_quat_mat4(q, r);
	glm_mat4_mul(t, r, t); /* a unit rotation and a translation: no overflow */
	s[0][0] = x->sc[0];
	s[1][1] = x->sc[1];
	s[2][2] = x->sc[2];
	sgi_mat4_mul_sat((float *)t, (float *)s, (float *)t);
	memcpy(m, x->m, sizeof m);
	sgi_mat4_mul_sat((float *)t, (float *)m, (float *)t);
	compose_done(n, t);
}
