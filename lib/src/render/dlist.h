/*
 * dlist.h — draw lists (paper 5): what the view stage hands the render
 * stage, and the emit calls that fill them.
 *
 * A list is opcode/value/data entries, one set of passes per stereo
 * channel.  Transforms and merged state are copied into the list, its
 * arenas (matrices, merged properties) or the entries themselves (a
 * translated leaf's column).  What a version holds — a primitive, a node's
 * packed properties, a node's callbacks — is a pointer into that immutable
 * version, kept alive by the list's pin until the render stage is done with
 * it: frame accurate by construction, and the view stage need not read it.
 * A list's size is bounded by the scene's: at most a few entries per node
 * and primitive visited.
 *
 * The emit calls are inline: the view stage calls them per leaf, and a
 * call into another file there would cost what it draws.  An arena grows
 * out of line (dlist.c); each call answers NULL or UINT32_MAX without
 * memory and changes nothing then.
 */
#ifndef SGI_DLIST_H
#define SGI_DLIST_H

#include <string.h>

#include "internal.h"

enum sgi_op {
	SGI_OP_MATRIX = 0,  /* value: matrix index (modelview); aux non-NULL: it scales */
	SGI_OP_PROPS,       /* value: props index (effective render properties) */
	SGI_OP_DRAW,        /* data: prim version, aux: texture version or NULL, value: prim slot */
	SGI_OP_LIGHTS,      /* value: matrix index the lights are in; data: params */
	SGI_OP_LIGHTS_OFF,  /* back to the default light */
	SGI_OP_FOG,         /* data: params (NULL: fog off) */
	SGI_OP_CLIP,        /* value: matrix index; data: params (NULL: all off) */
	SGI_OP_CALLBACK,    /* data: node version; value: node slot; aux: NULL pre, else post */
	SGI_OP_PROJECTION,  /* value: matrix index (projection) */
	SGI_OP_XLATE,       /* value: matrix index, | SGI_DL_SCALES if it scales; col: the
	                   modelview is that matrix translated by col (w 1): a
	                   translated leaf, a quarter of a matrix in the list */
	SGI_OP_PROPS_SET,   /* value: props index; data: a node's interned packing, its
	                   props over those (the view stage never reads them:
	                   they lie in a block of their own, internal.h) */
	SGI_OP_LEAF_BASE,   /* value: matrix index, | SGI_DL_SCALES if it scales; base: a
	                   props index: what the SGI_OP_LEAF entries after it
	                   translate and set their props over */
	SGI_OP_LEAF_PRIM,   /* as SGI_OP_DRAW, draws nothing: what they draw */
	SGI_OP_LEAF,        /* x, yz: the leaf's translation over the base matrix;
	                   pset NULL or a packing over the base props; then
	                   the leaf primitive's draw.  One entry for the common
	                   leaf where three took 72 bytes: a list of about a
	                   third of the size (docs/renderer.md) */
};
#define SGI_DL_SCALES 0x80000000u /* matrix indices stay below it (sgi_dl_add_matrix) */

struct sgi_dl_entry {
	uint32_t op;
	union {
		uint32_t value;
		float x;      /* SGI_OP_LEAF */
	};
	union {
		struct { const void *data, *aux; };
		float col[4]; /* SGI_OP_XLATE */
		struct { float yz[2]; const void *pset; }; /* SGI_OP_LEAF */
		uint32_t base; /* SGI_OP_LEAF_BASE */
	};
};
_Static_assert(sizeof(struct sgi_dl_entry) == 24, "a common leaf's draw is one entry of 24 bytes");

/* A transparent draw, sorted back to front by its eye-space depth. */
struct sgi_dl_sorted {
	float depth;
	uint32_t matrix, props, slot;
	const struct sgi_prim_ver *prim;
	const struct sgi_tex_ver *tex;
	const struct sgi_params *lights; /* lights in effect there (NULL: default) */
	uint32_t lights_mat;
	int normalize;                  /* the modelview scales */
};

struct sgi_dl_vec { struct sgi_dl_entry *e; uint32_t n, cap; };

/* One pass list set for one stereo channel. */
struct sgi_dl_chan {
	struct sgi_dl_vec opaque, overlay;
	struct sgi_dl_sorted *trans;
	uint32_t ntrans, captrans;
	uint32_t proj;        /* matrix index of the 3D projection */
	uint32_t proj2d;      /* matrix index of the 2D projection */
};

struct sgi_dlist {
	struct sgi_dl_chan ch[2]; /* mono/left, right */
	int nchan;
	float (*mat)[16]; uint32_t nmat, capmat;
	sg_props *props; uint32_t nprops, capprops;
	float clear[4];
	uint64_t seq;         /* snapshot drawn */
	uint64_t want;        /* nonzero: draw this snapshot (a wall's, pinned by it) */
	int pin;              /* keeps what this list references alive; -1: none (a scratch list) */
	uint64_t draws, culled, errors;
	uint64_t view_ns;
	sg_status status;     /* SG_ENOMEM if something could not be listed */
	uint64_t frame;
};

/* dlist.c */
void sgi_dlist_reset(struct sgi_dlist *d);
void sgi_dlist_free(struct sgi_dlist *d);
/* Sorts channel ch's transparent draws back to front. */
void sgi_dl_sort_trans(struct sgi_dl_chan *ch);
/* Room for need elements of elem bytes in *ptr (capacity *cap, doubled
 * from 64); -1, changing nothing, without memory. */
int sgi_dl_grow(void **ptr, uint32_t *cap, uint32_t need, size_t elem);

/* Appends k entries to l: where they go, or NULL without memory. */
static inline struct sgi_dl_entry *sgi_dl_push(struct sgi_dl_vec *l, uint32_t k)
{
	struct sgi_dl_entry *e;
	if (l->n + k > l->cap && sgi_dl_grow((void **)&l->e, &l->cap, l->n + k, sizeof *l->e))
		return NULL;
	e = &l->e[l->n];
	l->n += k;
	return e;
}

/* Copies a matrix into the arena: its index, or UINT32_MAX. */
static inline uint32_t sgi_dl_add_matrix(struct sgi_dlist *d, const float *m)
{
	if (d->nmat == d->capmat &&
	    (d->nmat >= SGI_DL_SCALES - 1 || sgi_dl_grow((void **)&d->mat, &d->capmat, d->nmat + 1, sizeof *d->mat)))
		return UINT32_MAX;
	memcpy(d->mat[d->nmat], m, sizeof d->mat[0]);
	return d->nmat++;
}

/* A slot for one more set of effective props: its index, or UINT32_MAX. */
static inline uint32_t sgi_dl_new_props(struct sgi_dlist *d)
{
	if (d->nprops == d->capprops && sgi_dl_grow((void **)&d->props, &d->capprops, d->nprops + 1, sizeof *d->props))
		return UINT32_MAX;
	return d->nprops++;
}

#endif
