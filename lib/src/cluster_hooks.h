/*
 * cluster_hooks.h — what the wall (render/wall.c) needs from a cluster.
 *
 * The core never links MPI: the optional cluster module (lib/src/cluster/,
 * sg/cluster.h) fills this table, and a wall with a cluster calls through
 * it.  Every hook is collective (all ranks, same order) and bounded: it
 * answers SG_ETIMEDOUT or SG_EREMOTE, with a message naming the rank,
 * instead of waiting for ever.
 */
#ifndef SG_CLUSTER_HOOKS_H
#define SG_CLUSTER_HOOKS_H

#include "internal.h"

struct sg_wall_geom { int cols, rows, tile_width, tile_height; };

struct sg_cluster_hooks {
	int (*rank)(sg_cluster *c);
	int (*size)(sg_cluster *c);
	/* Agrees on one snapshot for the frame, one that every replica has
	 * applied, and pins it in `pin`; every rank answers the same *snap. */
	sg_status (*frame_sync)(sg_cluster *c, sg_scene *s, int pin, uint64_t *snap);
	/* The swap barrier: every rank's tiles are done. */
	sg_status (*swap)(sg_cluster *c);
	/* Tiles to rank 0: imgs[i] is tile ids[i] of this rank; rank 0 blits
	 * every rank's into out (allocated by the caller).  With `swap` the
	 * swap barrier travels with the tiles (both posted, then both waited
	 * for), and *wait_ns tells how long that took. */
	sg_status (*gather)(sg_cluster *c, const struct sg_wall_geom *g, const sg_image *imgs, const int *ids, int n,
	                    sg_image *out, int swap, uint64_t *wait_ns);
	/* A plain barrier (wall creation and destruction). */
	sg_status (*barrier)(sg_cluster *c, const char *what);
};

/* Every cluster object starts with this. */
struct sg_cluster { const struct sg_cluster_hooks *hooks; };

#endif
