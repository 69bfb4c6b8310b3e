/*
 * view.h — the view stage (paper 5) and its sink, the renderer's one
 * deliberate plug-in.
 *
 * The view stage traverses: camera, transforms, hierarchical culling, LOD,
 * switch, masks, view callbacks.  What becomes of what it finds visible is
 * the sink's:
 *   - the draw-list builder (multistage modes, sgi_dl_builder in dlist.c):
 *     no hooks, the traversal lists everything through dlist.h's inline
 *     emit calls — no indirect call per leaf;
 *   - the serial executor (stage.c): executes each opaque-pass entry as it
 *     is emitted and the rest of a channel at its end, publishing a
 *     stereo pair's eyes;
 *   - the picker (pick.c): tests each primitive against a pixel's ray.
 * The hooks run per channel, except `entry` (serial: one per GL call
 * anyway) and `prim` (picking, off the frame path).
 */
#ifndef SGI_VIEW_H
#define SGI_VIEW_H

#include "dlist.h"

struct sg_pipe;

/* A primitive the 3D passes would draw, as a picker sees it. */
struct sgi_view_prim {
	const float *model;      /* node frame -> camera frame */
	const float *proj_view;  /* camera frame -> clip */
	uint32_t node_slot, node_gen, prim_slot;
	const struct sgi_prim_ver *pv;
};

struct sgi_view_sink {
	/* Each entry of a channel's opaque pass instead of listing it.  NULL:
	 * listed. */
	void (*entry)(struct sgi_view_sink *k, struct sgi_dlist *d, const struct sgi_dl_entry *e);
	/* Each primitive of the 3D passes instead of listing it; render
	 * callbacks are not listed either.  NULL: listed. */
	void (*prim)(struct sgi_view_sink *k, const struct sgi_view_prim *vp);
	/* Around each channel's traversal (after its transparent draws are
	 * sorted); NULL: nothing to do. */
	void (*channel_begin)(struct sgi_view_sink *k, struct sgi_dlist *d, int ch);
	void (*channel_end)(struct sgi_view_sink *k, struct sgi_dlist *d, int ch);
	int mono;                /* one channel whatever the pipe's stereo (picking) */
};

/* The draw-list builder (dlist.c): every hook NULL. */
extern struct sgi_view_sink sgi_dl_builder;

/*
 * Fills d from the graph below root at the snapshot the call takes, into
 * sink k; holds the reader section only while traversing (the frame's,
 * under an exclusive frame section), and sets d's pin if it has one.
 * d->status: SG_ESTALE for a stale root, SG_ENOMEM if something could not
 * be listed.
 */
void sgi_view_stage(struct sg_pipe *p, struct sgi_dlist *d, sg_node root, struct sgi_view_sink *k);

#endif
