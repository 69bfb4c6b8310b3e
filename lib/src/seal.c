/*
 * seal.c — sealing of node versions (seal.h).
 */
#include "seal.h"

void sg_node_seal(struct sg_node_ver *n)
{
	uint32_t c = sg_ids_count(n->prims);
	n->empty = (uint8_t)(n->box.empty != 0);
	n->has_cb = n->view_pre || n->view_post || n->render_pre || n->render_post || n->switch_cb;
	n->nprim = c <= 1 ? (uint8_t)c : SG_NODE_PRIMS_OUT;
	n->prim0 = c ? sg_ids_at(n->prims, 0) : UINT32_MAX;
	n->opacity = n->props.opacity;
	n->props_len = sg_props_pack(&n->pprops, &n->props);
	n->xlate = 1;
	for (int i = 0; i < 16; i++)
		if (i < 12 || i == 15)
			n->xlate &= n->local[i] == (i % 5 == 0 ? 1.0f : 0.0f);
}
