/*
 * seal.c — sealing of node versions, and the packed properties (seal.h).
 */
#include "seal.h"

void sgi_node_seal(struct sgi_node_ver *n)
{
	uint32_t c = sgi_ids_count(n->prims);
	const struct sgi_node_ext *x = sgi_node_ext(n);
	n->empty = (uint8_t)(n->box.empty != 0);
	n->has_cb = x->view_pre || x->view_post || x->render_pre || x->render_post || x->switch_cb;
	n->nprim = c <= 1 ? (uint8_t)c : SGI_NODE_PRIMS_OUT;
	n->prim0 = c ? sgi_ids_at(n->prims, 0) : UINT32_MAX;
	n->psets = (uint8_t)((n->pprops.set ? SGI_PSETS_ANY : 0) |
	                     (n->pprops.set & SG_PROP_OPACITY ? SGI_PSETS_OPACITY : 0));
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

void sgi_node_props_store(struct sgi_node_ver *n, const sg_props *pr)
{
	uint32_t used = sgi_props_pack(&n->pprops, pr);
	/* Zero to the block's end: clones copy it, change sets carry it and
	 * the digest mixes it (kind.c), so it must be the packing's alone. */
	memset((char *)&n->pprops + used, 0, sgi_node_ver_bytes(pr->set) - offsetof(struct sgi_node_ver, pprops) - used);
	n->opacity = (pr->set & SG_PROP_OPACITY) ? pr->opacity : 0;
}

void sgi_node_props_load(const struct sgi_node_ver *n, sg_props *out)
{
	sg_props none;
	memset(&none, 0, sizeof none);
	sgi_props_unpack(out, &none, (const unsigned char *)&n->pprops);
	out->set = n->pprops.set; /* unpack keeps base's */
}
