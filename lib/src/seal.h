/*
 * seal.h — sealing: the summary fields a version carries for readers.
 *
 * Below the writer API (txn.c calls it; it calls nothing above it): what
 * it derives depends on the version alone.  The property packing is the
 * renderer's format (render/props_pack.h): the one arrow from the core
 * into the renderer, to a leaf that depends on nothing of either.
 */
#ifndef SG_SEAL_H
#define SG_SEAL_H

#include "internal.h"

/* Fills n's sealed fields (internal.h: empty, has_cb, nprim, prim0, xlate,
 * opacity, the packed properties) from the rest.  Every node version a
 * reader can see went through here: txn.c's commit, before the publishing
 * store. */
void sg_node_seal(struct sg_node_ver *n);

#endif
