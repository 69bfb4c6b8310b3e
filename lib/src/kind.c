/*
 * kind.c — the descriptors of the object kinds (kind.h) and their
 * defaults.
 */
#include "kind.h"

static void node_init(struct sg_ver *v)
{
	static const float ident[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
	struct sg_node_ver *n = NODE(v);
	n->kind = SG_NODE_GROUP;
	n->switch_index = -1;
	n->mask = SG_MASK_DEFAULT;
	n->r[3] = 1.0f;
	n->sc[0] = n->sc[1] = n->sc[2] = 1.0f;
	memcpy(n->m, ident, sizeof ident);
	memcpy(n->local, ident, sizeof ident);
	n->identity = 1;
	sg_box_empty(&n->box);
}

static void prim_init(struct sg_ver *v) { sg_box_empty(&PRIM(v)->box); }

#define REF(T, f, type) {offsetof(T, f), type}
#define PLAIN(T, f) {offsetof(T, f), sizeof(((T *)0)->f)}
#define ATTR(i) REF(struct sg_prim_ver, a[i], SG_REF_BLOB)
_Static_assert(SG_ATTR_COUNT == 5, "one ATTR() below per primitive array");

const struct sg_kind_desc sg_kinds[SG_K_COUNT] = {
	[SG_K_NODE] = {
		.name = "node",
		.size = sizeof(struct sg_node_ver),
		.init = node_init,
		.nrefs = 4,
		.refs = {REF(struct sg_node_ver, children, SG_REF_IDS_BOXED), REF(struct sg_node_ver, prims, SG_REF_IDS),
		         REF(struct sg_node_ver, parents, SG_REF_IDS), REF(struct sg_node_ver, params, SG_REF_PARAMS)},
		.nlocal = 8,
		.local = {offsetof(struct sg_node_ver, view_pre), offsetof(struct sg_node_ver, view_post),
		          offsetof(struct sg_node_ver, render_pre), offsetof(struct sg_node_ver, render_post),
		          offsetof(struct sg_node_ver, switch_cb), offsetof(struct sg_node_ver, view_user),
		          offsetof(struct sg_node_ver, render_user), offsetof(struct sg_node_ver, switch_user)},
		.ndigest = 17,
		.digest = {PLAIN(struct sg_node_ver, mask), PLAIN(struct sg_node_ver, kind),
		           PLAIN(struct sg_node_ver, lod_mode), PLAIN(struct sg_node_ver, lod_count),
		           PLAIN(struct sg_node_ver, center), PLAIN(struct sg_node_ver, radius),
		           PLAIN(struct sg_node_ver, local), PLAIN(struct sg_node_ver, box),
		           PLAIN(struct sg_node_ver, switch_index), PLAIN(struct sg_node_ver, props),
		           PLAIN(struct sg_node_ver, lod), PLAIN(struct sg_node_ver, t), PLAIN(struct sg_node_ver, r),
		           PLAIN(struct sg_node_ver, sc), PLAIN(struct sg_node_ver, m), PLAIN(struct sg_node_ver, name),
		           PLAIN(struct sg_node_ver, user)},
	},
	[SG_K_PRIM] = {
		.name = "primitive",
		.size = sizeof(struct sg_prim_ver),
		.init = prim_init,
		.nrefs = SG_ATTR_COUNT + 1,
		.refs = {ATTR(0), ATTR(1), ATTR(2), ATTR(3), ATTR(4), REF(struct sg_prim_ver, owners, SG_REF_IDS)},
		/* Not the key: keys name cache entries of this process's pipes and
		 * are unique across its scenes, so replicas draw their own. */
		.ndigest = 4,
		.digest = {PLAIN(struct sg_prim_ver, type), PLAIN(struct sg_prim_ver, tex),
		           PLAIN(struct sg_prim_ver, tex_gen), PLAIN(struct sg_prim_ver, box)},
	},
	[SG_K_TEX] = {
		.name = "texture",
		.size = sizeof(struct sg_tex_ver),
		.nrefs = 2,
		.refs = {REF(struct sg_tex_ver, texels, SG_REF_BLOB), REF(struct sg_tex_ver, owners, SG_REF_BLOB)},
		.ndigest = 3,
		.digest = {PLAIN(struct sg_tex_ver, width), PLAIN(struct sg_tex_ver, height),
		           PLAIN(struct sg_tex_ver, params)},
	},
};
