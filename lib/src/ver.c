/*
 * ver.c — versions: creation with defaults, copy-on-write clones, freeing,
 * all driven by the kind's descriptor (kind.h).
 *
 * A clone shares every blob and parameter block with its original (taking
 * references), so a transform edit copies a few hundred bytes, never a
 * vertex array or a child list (and a list edit copies one path, ids.c).
 * A node's out-of-line block (sg_node_ext) is shared the same way, and
 * copied by sg_node_ext_mut before a write.
 */
#include <stdlib.h>

#include "kind.h"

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

static void node_ext_ref(struct sg_node_ext *x)
{
	if (x) /* relaxed: the caller holds a reference */
		atomic_fetch_add_explicit(&x->refs, 1, memory_order_relaxed);
}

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

void sg_ref_take(int type, void *p)
{
	if (type == SG_REF_BLOB)
		sg_blob_ref(p);
	else if (type == SG_REF_PARAMS)
		params_ref(p);
	else if (type == SG_REF_NODE_EXT)
		node_ext_ref(p);
	else
		sg_ids_ref(p);
}

void sg_ref_drop(int type, void *p)
{
	if (type == SG_REF_BLOB)
		sg_blob_unref(p);
	else if (type == SG_REF_PARAMS)
		sg_params_unref(p);
	else if (type == SG_REF_NODE_EXT)
		sg_node_ext_unref(p);
	else
		sg_ids_unref(p);
}

struct sg_ver *sg_ver_new(int kind)
{
	const struct sg_kind_desc *d = &sg_kinds[kind];
	struct sg_ver *v = sg_malloc_lines(d->size);
	if (!v)
		return NULL;
	memset(v, 0, d->size);
	v->kind = (uint8_t)kind;
	if (d->init)
		d->init(v);
	return v;
}

struct sg_ver *sg_ver_clone(const struct sg_ver *src)
{
	const struct sg_kind_desc *d = &sg_kinds[src->kind];
	struct sg_ver *v = sg_malloc_lines(d->size);
	int i;
	if (!v)
		return NULL;
	memcpy(v, src, d->size);
	v->older = NULL;
	for (i = 0; i < d->nrefs; i++)
		sg_ref_take(d->refs[i].type, sg_ref_get(v, &d->refs[i]));
	return v;
}

void sg_ver_free(struct sg_ver *v)
{
	const struct sg_kind_desc *d;
	int i;
	if (!v)
		return;
	d = &sg_kinds[v->kind];
	for (i = 0; i < d->nrefs; i++)
		sg_ref_drop(d->refs[i].type, sg_ref_get(v, &d->refs[i]));
	sg_free(v);
}
