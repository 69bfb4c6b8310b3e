/*
 * seal.h — sealing: the summary fields a version carries for readers;
 * and a node's properties, which it keeps packed only.
 *
 * Below the writer API (txn.c and params.c call it; it calls nothing above
 * it): what it derives depends on the version alone.  The property packing
 * is the renderer's format (render/props_pack.h): the one arrow from the
 * core into the renderer, to a leaf that depends on nothing of either.
 */
#ifndef SGI_SEAL_H
#define SGI_SEAL_H

#include "internal.h"

/* Fills n's sealed fields (internal.h: psets, empty, has_cb, nprim,
 * prim0, xlate, col) from the rest.  Every node version a reader can see
 * went through here: txn.c's commit, before the publishing store. */
void sgi_node_seal(struct sgi_node_ver *n);

/* Stores pr (checked) as n's properties: packed at once, the packing being
 * the only copy (pprops; opacity beside it), so that a version carries no
 * 92-byte sg_props as set (docs/design.md, "Memory per node").  n's block
 * must be of sgi_node_ver_bytes(pr->set) (sgi_w_edit_bytes). */
void sgi_node_props_store(struct sgi_node_ver *n, const sg_props *pr);
/* The properties n itself sets, unpacked; a field not in set reads as 0. */
void sgi_node_props_load(const struct sgi_node_ver *n, sg_props *out);

#endif
