/*
 * dlist.c — draw lists' arenas (dlist.h): growth, reset, release, and the
 * transparent pass's order.
 */
#include <stdlib.h>

#include "view.h"

int sgi_dl_grow(void **ptr, uint32_t *cap, uint32_t need, size_t elem)
{
	uint32_t nc;
	void *np;
	if (need <= *cap)
		return 0;
	nc = *cap ? *cap : 64;
	while (nc < need)
		nc *= 2;
	if (!(np = sgi_realloc(*ptr, (size_t)nc * elem)))
		return -1;
	*ptr = np;
	*cap = nc;
	return 0;
}

void sgi_dlist_reset(struct sgi_dlist *d)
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

void sgi_dlist_free(struct sgi_dlist *d)
{
	int c;
	for (c = 0; c < 2; c++) {
		sgi_free(d->ch[c].opaque.e);
		sgi_free(d->ch[c].overlay.e);
		sgi_free(d->ch[c].trans);
	}
	sgi_free(d->mat);
	sgi_free(d->props);
	memset(d, 0, sizeof *d);
}

static int cmp_depth(const void *a, const void *b)
{
	float da = ((const struct sgi_dl_sorted *)a)->depth, db = ((const struct sgi_dl_sorted *)b)->depth;
	/* Back to front: most negative eye z first. */
	return da < db ? -1 : da > db;
}

void sgi_dl_sort_trans(struct sgi_dl_chan *ch)
{
	if (ch->ntrans > 1)
		qsort(ch->trans, ch->ntrans, sizeof *ch->trans, cmp_depth);
}

/* The view stage's default: everything listed (view.h). */
struct sgi_view_sink sgi_dl_builder;
