/*
 * ver.c — versions: creation with defaults, copy-on-write clones, freeing,
 * all driven by the kind's descriptor (kind.h).
 *
 * A clone shares every blob and parameter block with its original (taking
 * references), so a transform edit copies a few hundred bytes, never a
 * vertex array or a child list (and a list edit copies one path, ids.c).
 * A node's out-of-line block (sgi_node_ext) is shared the same way, and
 * copied by sgi_node_ext_mut before a write.
 */
#include <stdlib.h>

#include "kind.h"
#include "props_intern.h"
#include "recycle.h"
#include "slab.h"

static void params_ref(struct sgi_params *p)
{
	if (p)
		atomic_fetch_add_explicit(&p->refs, 1, memory_order_relaxed);
}

void sgi_params_unref(struct sgi_params *p)
{
	if (p && atomic_fetch_sub_explicit(&p->refs, 1, memory_order_acq_rel) == 1)
		sgi_free(p);
}

static void node_ext_ref(struct sgi_node_ext *x)
{
	if (x) /* relaxed: the caller holds a reference */
		atomic_fetch_add_explicit(&x->refs, 1, memory_order_relaxed);
}

void sgi_node_ext_unref(struct sgi_node_ext *x)
{
	/* acq_rel: the last holder sees every other holder's reads done. */
	if (x && atomic_fetch_sub_explicit(&x->refs, 1, memory_order_acq_rel) == 1)
		sgi_free(x);
}

struct sgi_node_ext *sgi_node_ext_mut(struct sgi_node_ver *n)
{
	struct sgi_node_ext *x;
	/* Acquire: pairs with the release of the holders that let go, so no
	 * reader of theirs still reads what we are about to write. */
	if (n->ext && atomic_load_explicit(&n->ext->refs, memory_order_acquire) == 1)
		return n->ext;
	if (!(x = sgi_malloc_lines(sizeof *x)))
		return NULL;
	memcpy(x, sgi_node_ext(n), sizeof *x);
	atomic_init(&x->refs, 1);
	if (!n->ext) /* the translation moves in with the rest */
		sgi_node_ext_take_col(x, n->col);
	sgi_node_ext_unref(n->ext);
	n->ext = x;
	return x;
}

void sgi_ref_take(int type, void *p)
{
	if (type == SGI_REF_BLOB)
		sgi_blob_ref(p);
	else if (type == SGI_REF_PARAMS)
		params_ref(p);
	else if (type == SGI_REF_NODE_EXT)
		node_ext_ref(p);
	else if (type == SGI_REF_PROPS)
		sgi_props_ref(p);
	else
		sgi_ids_ref(p);
}

void sgi_ref_drop(int type, void *p)
{
	if (type == SGI_REF_BLOB)
		sgi_blob_unref(p);
	else if (type == SGI_REF_PARAMS)
		sgi_params_unref(p);
	else if (type == SGI_REF_NODE_EXT)
		sgi_node_ext_unref(p);
	else if (type == SGI_REF_PROPS)
		sgi_props_unref(p);
	else
		sgi_ids_unref(p);
}

/* Node versions are what every commit copies: they come from and go back
 * to a recycle bin (recycle.h), whose blocks are the arena's (slab.h); the
 * other kinds' are rare. */
_Static_assert(sizeof(struct sgi_node_ver) <= SGI_SLAB_BLOCK, "a node version is one arena block");
struct sgi_ver *sgi_ver_alloc(int kind)
{
	return kind == SGI_K_NODE ? sgi_recycle_get(SGI_BIN_NODE_VER, sizeof(struct sgi_node_ver))
	                          : sgi_malloc_lines(sgi_kinds[kind].size);
}

static void ver_free_block(struct sgi_ver *v)
{
	if (v->kind == SGI_K_NODE)
		sgi_recycle_put(SGI_BIN_NODE_VER, v, sizeof(struct sgi_node_ver));
	else
		sgi_free(v);
}

struct sgi_ver *sgi_ver_new(int kind)
{
	const struct sgi_kind_desc *d = &sgi_kinds[kind];
	struct sgi_ver *v = sgi_ver_alloc(kind);
	if (!v)
		return NULL;
	memset(v, 0, d->size);
	v->kind = (uint8_t)kind;
	if (d->init)
		d->init(v);
	return v;
}

struct sgi_ver *sgi_ver_clone(const struct sgi_ver *src)
{
	const struct sgi_kind_desc *d = &sgi_kinds[src->kind];
	struct sgi_ver *v = sgi_ver_alloc(src->kind);
	int i;
	if (!v)
		return NULL;
	memcpy(v, src, d->size);
	v->older = NULL;
	for (i = 0; i < d->nrefs; i++)
		sgi_ref_take(d->refs[i].type, sgi_ref_get(v, &d->refs[i]));
	return v;
}

void sgi_ver_free(struct sgi_ver *v)
{
	const struct sgi_kind_desc *d;
	int i;
	if (!v)
		return;
	d = &sgi_kinds[v->kind];
	for (i = 0; i < d->nrefs; i++)
		sgi_ref_drop(d->refs[i].type, sgi_ref_get(v, &d->refs[i]));
	ver_free_block(v);
}
