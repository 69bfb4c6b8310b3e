/*
 * seal.h — sealing: the summary fields a version carries for readers.
 *
 * Below the writer API (txn.c and params.c call it; it calls nothing above
 * it): what it derives depends on the version alone.
 */
#ifndef SGI_SEAL_H
#define SGI_SEAL_H

#include "internal.h"

/* Fills n's sealed fields (internal.h: psets, has_cb, nprim,
 * prim0, xlate) from the rest.  Every node version a reader can see
 * went through here: txn.c's commit, before the publishing store. */
void sgi_node_seal(struct sgi_node_ver *n);

#endif
