/*
 * bounds.c — boxes and the composition of a node's local transform, on cglm.
 */
#include <cglm/cglm.h>
#include <float.h>

#include "internal.h"

void sg_box_empty(struct sg_box *b)
{
	b->min[0] = b->min[1] = b->min[2] = FLT_MAX;
	b->max[0] = b->max[1] = b->max[2] = -FLT_MAX;
	b->empty = 1;
}

void sg_box_add_point(struct sg_box *b, const float p[3])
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

void sg_box_add_box(struct sg_box *b, const struct sg_box *o)
{
	if (o->empty)
		return;
	sg_box_add_point(b, o->min);
	sg_box_add_point(b, o->max);
}

void sg_box_add_transformed(struct sg_box *b, const struct sg_box *o, const float m[16])
{
	vec3 box[2], out[2];
	mat4 mm;
	if (o->empty)
		return;
	memcpy(mm, m, sizeof mm);
	glm_vec3_copy((float *)o->min, box[0]);
	glm_vec3_copy((float *)o->max, box[1]);
	glm_aabb_transform(box, mm, out);
	sg_box_add_point(b, out[0]);
	sg_box_add_point(b, out[1]);
}

void sg_node_compose_local(struct sg_node_ver *n)
{
	mat4 t, r, m;
	versor q;
	glm_translate_make(t, n->t);
	glm_vec4_copy(n->r, q);
	glm_quat_mat4(q, r);
	glm_mat4_mul(t, r, t);
	glm_scale(t, n->sc);
	memcpy(m, n->m, sizeof m);
	glm_mat4_mul(t, m, t);
	memcpy(n->local, t, sizeof t);
	{
		mat4 id = GLM_MAT4_IDENTITY_INIT;
		n->identity = memcmp(t, id, sizeof t) == 0;
	}
}
