/*
 * seal.c — sealing of node versions (seal.h).
 */
#include "seal.h"
#include "props_intern.h"

void sgi_node_seal(struct sgi_node_ver *n)
{
	uint32_t c = sgi_ids_count(n->prims);
	const struct sgi_node_ext *x = sgi_node_ext(n);
	n->has_cb = x->view_pre || x->view_post || x->render_pre || x->render_post || x->switch_cb;
	n->nprim = c <= 1 ? (uint8_t)c : SGI_NODE_PRIMS_OUT;
	n->prim0 = c ? sgi_ids_at(n->prims, 0) : UINT32_MAX;
	/* A node that sets nothing holds no block (sg_node_set_props). */
	n->psets = (uint8_t)(n->props ? SGI_PSETS_ANY | (n->props->p.set & SG_PROP_OPACITY ? SGI_PSETS_OPACITY : 0) : 0);
	/* col is current (sgi_node_compose_local); without a block the
	 * matrix is the translation (internal.h). */
	n->xlate = SGI_XLATE;
	for (int i = 0; n->ext && i < 12; i++)
		n->xlate &= n->ext->local[i] == (i % 5 == 0 ? 1.0f : 0.0f);
	n->xlate &= n->col[3] == 1.0f;
	/* The view stage's common leaf in one compare of line 0. */
	if (n->xlate && c == 1 && !sgi_ids_count(n->children) && !n->params && !n->has_cb)
		n->xlate |= SGI_XLATE_LEAF;
}
