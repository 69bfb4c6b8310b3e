/*
 * dlist.c — draw lists' arenas (dlist.h): growth, reset, release, and the
 * transparent pass's order.
 */
#include <stdlib.h>

#include "view.h"

int sg_dl_grow(void **ptr, uint32_t *cap, uint32_t need, size_t elem)
{
	uint32_t nc;
	void *np;
	if (need <= *cap)
		return 0;
	nc = *cap ? *cap : 64;
	while (nc < need)
		nc *= 2;
	if (!(np = sg_realloc(*ptr, (size_t)nc * elem)))
		return -1;
	*ptr = np;
	*cap = nc;
	return 0;
}

void sg_dlist_reset(struct sg_dlist *d)
{
	int c;
	for (c = 0; c < 2; c++) {
		d->ch[c].opaque.n = d->ch[c].overlay.n = 0;
		d->ch[c].ntrans = 0;
		d->ch[c].proj = UINT32_MAX;
	}
	d->nmat = d->nprops = 0;
	d->draws = d->culled = d->errors = 0;
	d->status = SG_OK;
}

void sg_dlist_free(struct sg_dlist *d)
{
	int c;
	for (c = 0; c < 2; c++) {
		sg_free(d->ch[c].opaque.e);
		sg_free(d->ch[c].overlay.e);
		sg_free(d->ch[c].trans);
	}
	sg_free(d->mat);
	sg_free(d->props);
	memset(d, 0, sizeof *d);
}

static int cmp_depth(const void *a, const void *b)
{
	float da = ((const struct sg_dl_sorted *)a)->depth, db = ((const struct sg_dl_sorted *)b)->depth;
	/* Back to front: most negative eye z first. */
	return da < db ? -1 : da > db;
}

void sg_dl_sort_trans(struct sg_dl_chan *ch)
{
	if (ch->ntrans > 1)
		qsort(ch->trans, ch->ntrans, sizeof *ch->trans, cmp_depth);
}

/* The view stage's default: everything listed (view.h). */
struct sg_view_sink sg_dl_builder;
