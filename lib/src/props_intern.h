/*
 * props_intern.h — a node's properties, interned: one block per distinct
 * packing, shared by every node version that sets those props.
 *
 * A scene's leaves set a few materials many times over (the benchmark's
 * million leaves, 192 colours; a CAD assembly, its parts' finishes), so a
 * version holds a pointer to a shared block instead of its own packing
 * (docs/design.md, "Memory per node").  The packing is the renderer's
 * format (render/props_pack.h): draw lists refer to a block's packing by
 * address.  This file and props_intern.c are the core's one arrow into
 * the renderer, to a leaf that depends on the public sg_props alone.
 *
 * Reclamation invariant: a block is immutable from its interning to its
 * free.  Its count is its holders' (node versions, and a writer between
 * interning and storing); it is freed with the last, and a version is
 * freed only after its grace period, so a reader that reached a version
 * reaches its block, and so does a draw list whose frame pins it.  The
 * table's lock orders a lookup against the last release: a count reaches
 * 0 only under the lock (sgi_props_unref), and a lookup takes its
 * reference under the lock, so it never revives a block being freed.
 */
#ifndef SGI_PROPS_INTERN_H
#define SGI_PROPS_INTERN_H

#include "internal.h"
#include "render/props_pack.h"

struct sgi_props_blk {
	_Atomic uint32_t refs;
	uint32_t hash;              /* of the packing's len bytes */
	struct sgi_props_blk *next; /* the table's chain, under its lock */
	float opacity;              /* the packing's, if it sets one; else 0 */
	uint32_t len;               /* sgi_props_packed_len(p.set) */
	struct sgi_props_packed p;  /* zero past len */
};

/* The block of pr's packing, with one reference for the caller; NULL when
 * out of memory (no error is set: the caller reports). */
struct sgi_props_blk *sgi_props_intern(const sg_props *pr);
/* The same from a packing's len bytes (a change set's, repl.c); len must
 * be sgi_props_packed_len of the packing's set mask. */
struct sgi_props_blk *sgi_props_intern_packed(const void *packing, uint32_t len);
/* Takes / drops one reference (NULL accepted). */
void sgi_props_ref(struct sgi_props_blk *b);
void sgi_props_unref(struct sgi_props_blk *b);
/* The props b sets, unpacked (a field not set reads as 0); b may be NULL
 * (none set). */
void sgi_props_load(const struct sgi_props_blk *b, sg_props *out);
/* Blocks alive in the process (tests). */
uint32_t sgi_props_interned(void);

#endif
