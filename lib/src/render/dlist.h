/*
 * dlist.h — draw lists (paper 5): what the view stage hands the render
 * stage, and the emit calls that fill them.
 *
 * A list is opcode/value/data entries, one set of passes per stereo
 * channel.  Transforms and small state are copied into the list, its
 * arenas (matrices, merged properties) or the entries themselves (a
 * translated leaf's column, a node's packed properties): frame accurate by
 * construction.  Heavy payload is a pointer to an immutable primitive
 * version, kept alive by the list's pin until the render stage is done with
 * it.  A list's size is bounded by the scene's: at most a few entries per
 * node and primitive visited.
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
	                   modelview is that matrix with this last column (a
	                   translated leaf: a quarter of a matrix in the list) */
	SGI_OP_PROPS_SET,   /* value: props index; pack on: a node's props over it, as
	                   sgi_props_pack packed them, running on into as many
	                   entries as they need (SGI_DL_PROPS_ENTRIES) */
};
#define SGI_DL_SCALES 0x80000000u /* matrix indices stay below it (sgi_dl_add_matrix) */

struct sgi_dl_entry {
	uint32_t op;
	uint32_t value;
	union {
		struct { const void *data, *aux; };
		float col[4]; /* SGI_OP_XLATE */
		unsigned char pack[16]; /* SGI_OP_PROPS_SET */
	};
};
/* SGI_OP_PROPS_SET: the entries, the first included, that len packed bytes take. */
#define SGI_DL_PROPS_ENTRIES(len) \
	(((len) + sizeof(struct sgi_dl_entry) - sizeof(((struct sgi_dl_entry *)0)->pack) - 1) / sizeof(struct sgi_dl_entry) + 1)
#define SGI_DL_PROPS_MAX 5
_Static_assert(16 + (SGI_DL_PROPS_MAX - 1) * 24 == SGI_PROPS_PACKED_BYTES && sizeof(struct sgi_dl_entry) == 24,
               "a packing's whole-entry copy stays inside it");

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
