/*
 * cluster_hooks.h — what the wall (render/wall.c) needs from a cluster.
 *
 * The core never links MPI: the optional cluster module (lib/src/cluster/,
 * sg/cluster.h) fills this table, and a wall with a cluster calls through
 * it.  Every hook is collective (all ranks, same order) and bounded: it
 * answers SG_ETIMEDOUT or SG_EREMOTE, with a message naming the rank,
 * instead of waiting for ever.
 */
#ifndef SGI_CLUSTER_HOOKS_H
#define SGI_CLUSTER_HOOKS_H

#include "internal.h"

struct sgi_wall_geom { int cols, rows, tile_width, tile_height; };

struct sgi_cluster_hooks {
	int (*rank)(sg_cluster *c);
	int (*size)(sg_cluster *c);
	/* Agrees on one snapshot for the frame, one that every replica has
	 * applied, and pins it in `pin`; every rank answers the same *snap.
	 * With depth L > 0 (a wall with latency L, at most SG_WALL_LATENCY_MAX),
	 * the agreements of the next L frames are in flight when it returns,
	 * and each call answers from the oldest. */
	sg_status (*frame_sync)(sg_cluster *c, sg_scene *s, int pin, int depth, uint64_t *snap);
	/* Completes the agreements posted ahead (wall destruction). */
	sg_status (*frame_end)(sg_cluster *c);
	/* The swap barrier: every rank's tiles are done, posted and waited for
	 * apart, up to SG_WALL_LATENCY_MAX frames' posted at once and waited
	 * for oldest first.  With `collect` the tiles go to rank 0 with it (imgs[i] is
	 * tile ids[i] of this rank; they must stay untouched until the wait),
	 * and the wait blits every rank's into out on rank 0 (allocated by the
	 * caller); *wait_ns tells how long the wait took. */
	sg_status (*gather_post)(sg_cluster *c, const struct sgi_wall_geom *g, const sg_image *imgs, const int *ids,
	                         int n, int collect);
	sg_status (*gather_wait)(sg_cluster *c, const struct sgi_wall_geom *g, const sg_image *imgs, const int *ids,
	                         int n, sg_image *out, uint64_t *wait_ns);
	/* A plain barrier (wall creation and destruction). */
	sg_status (*barrier)(sg_cluster *c, const char *what);
};

/* Every cluster object starts with this (zeroed by the cluster).  The
 * counts belong to wall.c, in the cluster's owner thread: the agreements
 * and swaps a pipelined wall leaves in flight sit in one ring per
 * cluster, which a second wall framing in between would take for its own,
 * so a wall with latency > 0 must be the cluster's only wall. */
struct sg_cluster {
	const struct sgi_cluster_hooks *hooks;
	int walls;      /* walls created on it and not destroyed */
	int pipelined;  /* of which with latency > 0 */
};

#endif
