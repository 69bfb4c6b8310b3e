/*
 * ver.c — versions: creation with defaults, copy-on-write clones, freeing.
 *
 * A clone shares every blob and parameter block with its original (taking
 * references), so a transform edit copies a few hundred bytes, never a
 * vertex array or a child list (and a list edit copies one path, ids.c).
 */
#include <stdlib.h>

#include "internal.h"

static const size_t ver_size[SG_K_COUNT] = {
	[SG_K_NODE] = sizeof(struct sg_node_ver),
	[SG_K_PRIM] = sizeof(struct sg_prim_ver),
	[SG_K_TEX] = sizeof(struct sg_tex_ver),
};

static void params_ref(struct sg_params *p)
{
	if (p)
		atomic_fetch_add_explicit(&p->refs, 1, memory_order_relaxed);
}

void sg_params_unref(struct sg_params *p)
{
	if (p && atomic_fetch_sub_explicit(&p->refs, 1, memory_order_acq_rel) == 1)
		sg_free(p);
}

const struct sg_node_ext sg_node_ext_none = {
	.switch_index = -1,
	.r = {0, 0, 0, 1},
	.sc = {1, 1, 1},
	.m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1},
};

void sg_node_ext_unref(struct sg_node_ext *x)
{
	/* acq_rel: the last holder sees every other holder's reads done. */
	if (x && atomic_fetch_sub_explicit(&x->refs, 1, memory_order_acq_rel) == 1)
		sg_free(x);
}

struct sg_node_ext *sg_node_ext_mut(struct sg_node_ver *n)
{
	struct sg_node_ext *x;
	/* Acquire: pairs with the release of the holders that let go, so no
	 * reader of theirs still reads what we are about to write. */
	if (n->ext && atomic_load_explicit(&n->ext->refs, memory_order_acquire) == 1)
		return n->ext;
	if (!(x = sg_malloc(sizeof *x)))
		return NULL;
	memcpy(x, sg_node_ext(n), sizeof *x);
	atomic_init(&x->refs, 1);
	if (!n->ext) /* the translation moves in with the rest */
		memcpy(x->t, n->local + 12, sizeof x->t);
	sg_node_ext_unref(n->ext);
	n->ext = x;
	return x;
}

static void node_defaults(struct sg_node_ver *n)
{
	static const float ident[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
	n->kind = SG_NODE_GROUP;
	n->mask = SG_MASK_DEFAULT;
	memcpy(n->local, ident, sizeof ident);
	n->props_len = 4; /* sg_props_pack of none: the mask alone */
	n->identity = 1;
	sg_box_empty(&n->box);
}

struct sg_ver *sg_ver_new(int kind)
{
	struct sg_ver *v = sg_malloc_lines(ver_size[kind]);
	if (!v)
		return NULL;
	memset(v, 0, ver_size[kind]);
	v->kind = (uint8_t)kind;
	if (kind == SG_K_NODE)
		node_defaults((struct sg_node_ver *)v);
	else if (kind == SG_K_PRIM)
		sg_box_empty(&((struct sg_prim_ver *)v)->box);
	return v;
}

struct sg_ver *sg_ver_clone(const struct sg_ver *src)
{
	struct sg_ver *v = sg_malloc_lines(ver_size[src->kind]);
	int i;
	if (!v)
		return NULL;
	memcpy(v, src, ver_size[src->kind]);
	v->older = NULL;
	switch (src->kind) {
	case SG_K_NODE: {
		struct sg_node_ver *n = (struct sg_node_ver *)v;
		sg_ids_ref(n->children);
		sg_ids_ref(n->parents);
		sg_ids_ref(n->prims);
		params_ref(n->params);
		if (n->ext) /* relaxed: the original holds a reference */
			atomic_fetch_add_explicit(&n->ext->refs, 1, memory_order_relaxed);
		break;
	}
	case SG_K_PRIM: {
		struct sg_prim_ver *p = (struct sg_prim_ver *)v;
		for (i = 0; i < SG_ATTR_COUNT; i++)
			sg_blob_ref(p->a[i]);
		sg_ids_ref(p->owners);
		break;
	}
	case SG_K_TEX: {
		struct sg_tex_ver *t = (struct sg_tex_ver *)v;
		sg_blob_ref(t->texels);
		sg_blob_ref(t->owners);
		break;
	}
	}
	return v;
}

void sg_ver_free(struct sg_ver *v)
{
	int i;
	if (!v)
		return;
	switch (v->kind) {
	case SG_K_NODE: {
		struct sg_node_ver *n = (struct sg_node_ver *)v;
		sg_ids_unref(n->children);
		sg_ids_unref(n->parents);
		sg_ids_unref(n->prims);
		sg_params_unref(n->params);
		sg_node_ext_unref(n->ext);
		break;
	}
	case SG_K_PRIM: {
		struct sg_prim_ver *p = (struct sg_prim_ver *)v;
		for (i = 0; i < SG_ATTR_COUNT; i++)
			sg_blob_unref(p->a[i]);
		sg_ids_unref(p->owners);
		break;
	}
	case SG_K_TEX: {
		struct sg_tex_ver *t = (struct sg_tex_ver *)v;
		sg_blob_unref(t->texels);
		sg_blob_unref(t->owners);
		break;
	}
	}
	sg_free(v);
}
