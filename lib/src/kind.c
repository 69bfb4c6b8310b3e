/*
 * kind.c — the descriptors of the object kinds (kind.h) and their
 * defaults.
 */
#include "kind.h"

/* A node's out-of-line fields when it has no block (internal.h). */
const struct sgi_node_ext sgi_node_ext_none = {
	.local = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1},
	.switch_index = -1,
	.r = {0, 0, 0, 1},
	.sc = {1, 1, 1},
	.m = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1},
};

static void node_init(struct sgi_ver *v)
{
	static const float origin[4] = {0, 0, 0, 1};
	struct sgi_node_ver *n = SGI_NODE(v);
	n->kind = SG_NODE_GROUP;
	n->mask = SG_MASK_DEFAULT;
	memcpy(n->col, origin, sizeof origin);
	n->identity = 1;
	n->empty = 1;
}

static void prim_init(struct sgi_ver *v) { sgi_box_empty(&SGI_PRIM(v)->box); }

#define REF(T, f, type) {offsetof(T, f), type}
#define PLAIN(T, f) {offsetof(T, f), sizeof(((T *)0)->f)}
#define ATTR(i) REF(struct sgi_prim_ver, a[i], SGI_REF_BLOB)
_Static_assert(SG_ATTR_COUNT == 5, "one ATTR() below per primitive array");

const struct sgi_kind_desc sgi_kinds[SGI_K_COUNT] = {
	[SGI_K_NODE] = {
		.name = "node",
		.size = sizeof(struct sgi_node_ver),
		.init = node_init,
		.nrefs = 6,
		.refs = {REF(struct sgi_node_ver, children, SGI_REF_IDS_BOXED), REF(struct sgi_node_ver, prims, SGI_REF_IDS),
		         REF(struct sgi_node_ver, parents, SGI_REF_IDS), REF(struct sgi_node_ver, params, SGI_REF_PARAMS),
		         REF(struct sgi_node_ver, ext, SGI_REF_NODE_EXT), REF(struct sgi_node_ver, props, SGI_REF_PROPS)},
		/* The props by their packing (the ref); the out-of-line block's
		 * fields by sgi_node_ext_desc.  The bounds with their empty
		 * flag: what is in bmin and bmax when empty is the defaults'. */
		.ndigest = 7,
		.digest = {PLAIN(struct sgi_node_ver, mask), PLAIN(struct sgi_node_ver, kind),
		           PLAIN(struct sgi_node_ver, lod_mode), PLAIN(struct sgi_node_ver, col),
		           PLAIN(struct sgi_node_ver, empty), PLAIN(struct sgi_node_ver, bmin),
		           PLAIN(struct sgi_node_ver, bmax)},
	},
	[SGI_K_PRIM] = {
		.name = "primitive",
		.size = sizeof(struct sgi_prim_ver),
		.init = prim_init,
		.nrefs = SG_ATTR_COUNT + 1,
		.refs = {ATTR(0), ATTR(1), ATTR(2), ATTR(3), ATTR(4), REF(struct sgi_prim_ver, owners, SGI_REF_IDS)},
		/* Not the key: keys name cache entries of this process's pipes and
		 * are unique across its scenes, so replicas draw their own. */
		.ndigest = 4,
		.digest = {PLAIN(struct sgi_prim_ver, type), PLAIN(struct sgi_prim_ver, tex),
		           PLAIN(struct sgi_prim_ver, tex_gen), PLAIN(struct sgi_prim_ver, box)},
	},
	[SGI_K_TEX] = {
		.name = "texture",
		.size = sizeof(struct sgi_tex_ver),
		.nrefs = 2,
		.refs = {REF(struct sgi_tex_ver, texels, SGI_REF_BLOB), REF(struct sgi_tex_ver, owners, SGI_REF_BLOB)},
		.ndigest = 3,
		.digest = {PLAIN(struct sgi_tex_ver, width), PLAIN(struct sgi_tex_ver, height),
		           PLAIN(struct sgi_tex_ver, params)},
	},
};

/* A node's out-of-line block: not a kind, but described the same way for
 * change sets and digests.  Its translation is digested apart (repl.c):
 * with no block it lives in the version's col.  Its local matrix is the
 * product of the factors digested here, and is not (the version's col,
 * its last column, is). */
#define EXT(f) offsetof(struct sgi_node_ext, f)
#define EXT_PLAIN(f) PLAIN(struct sgi_node_ext, f)
const struct sgi_kind_desc sgi_node_ext_desc = {
	.name = "node block",
	.size = sizeof(struct sgi_node_ext),
	.nlocal = 8,
	.local = {EXT(view_pre), EXT(view_post), EXT(render_pre), EXT(render_post), EXT(switch_cb), EXT(view_user),
	          EXT(render_user), EXT(switch_user)},
	.ndigest = 8,
	.digest = {EXT_PLAIN(switch_index), EXT_PLAIN(lod), EXT_PLAIN(lod_count), EXT_PLAIN(r), EXT_PLAIN(sc),
	           EXT_PLAIN(m), EXT_PLAIN(name), EXT_PLAIN(user)},
};
