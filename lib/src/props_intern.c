/*
 * props_intern.c — the process's table of property blocks (the invariant:
 * props_intern.h).
 *
 * One table for every scene: a block is a value, not a scene's object, and
 * a version can then be freed (by any scene's reclaimer) without finding
 * its scene.  Chained buckets, doubled when the blocks outnumber them; the
 * bucket array goes when the last block does, so an idle process holds
 * nothing.
 */
#include "props_intern.h"

static struct {
	pthread_mutex_t mu;
	struct sgi_props_blk **b; /* nb buckets, or NULL while n == 0 */
	uint32_t nb, n;
} tab = {PTHREAD_MUTEX_INITIALIZER, NULL, 0, 0};

static uint32_t hash_bytes(const void *p, uint32_t len)
{
	const unsigned char *c = p;
	uint32_t h = 2166136261u;
	for (uint32_t i = 0; i < len; i++)
		h = (h ^ c[i]) * 16777619u;
	return h;
}

/* Under the lock.  A failed growth keeps the chains longer, nothing else. */
static void grow(void)
{
	uint32_t nb = tab.nb ? 2 * tab.nb : 64, i;
	struct sgi_props_blk **b = sgi_malloc(nb * sizeof *b);
	if (!b)
		return;
	memset(b, 0, nb * sizeof *b);
	for (i = 0; i < tab.nb; i++)
		while (tab.b[i]) {
			struct sgi_props_blk *x = tab.b[i];
			tab.b[i] = x->next;
			x->next = b[x->hash & (nb - 1)];
			b[x->hash & (nb - 1)] = x;
		}
	sgi_free(tab.b);
	tab.b = b;
	tab.nb = nb;
}

struct sgi_props_blk *sgi_props_intern_packed(const void *packing, uint32_t len)
{
	uint32_t h = hash_bytes(packing, len);
	struct sgi_props_blk *x;
	pthread_mutex_lock(&tab.mu);
	for (x = tab.nb ? tab.b[h & (tab.nb - 1)] : NULL; x; x = x->next)
		if (x->hash == h && x->len == len && !memcmp(&x->p, packing, len)) {
			/* Relaxed: the lock orders it against the last release. */
			atomic_fetch_add_explicit(&x->refs, 1, memory_order_relaxed);
			pthread_mutex_unlock(&tab.mu);
			return x;
		}
	if (!(x = sgi_malloc(sizeof *x))) {
		pthread_mutex_unlock(&tab.mu);
		return NULL;
	}
	if (tab.n >= tab.nb)
		grow();
	if (!tab.nb) { /* the first block, and no room for buckets */
		sgi_free(x);
		pthread_mutex_unlock(&tab.mu);
		return NULL;
	}
	memset(x, 0, sizeof *x);
	atomic_init(&x->refs, 1);
	x->hash = h;
	x->len = len;
	memcpy(&x->p, packing, len);
	if (x->p.set & SG_PROP_OPACITY) {
		sg_props pr;
		sgi_props_load(x, &pr);
		x->opacity = pr.opacity;
	}
	x->next = tab.b[h & (tab.nb - 1)];
	tab.b[h & (tab.nb - 1)] = x;
	tab.n++;
	pthread_mutex_unlock(&tab.mu);
	return x;
}

struct sgi_props_blk *sgi_props_intern(const sg_props *pr)
{
	struct sgi_props_packed p;
	uint32_t len = sgi_props_pack(&p, pr);
	return sgi_props_intern_packed(&p, len);
}

void sgi_props_ref(struct sgi_props_blk *b)
{
	if (b) /* relaxed: the caller holds a reference */
		atomic_fetch_add_explicit(&b->refs, 1, memory_order_relaxed);
}

void sgi_props_unref(struct sgi_props_blk *b)
{
	struct sgi_props_blk **pp;
	uint32_t r;
	if (!b)
		return;
	/* Above 1, not the last: release, so that our reads of the block
	 * happen before the last holder's free. */
	r = atomic_load_explicit(&b->refs, memory_order_relaxed);
	while (r > 1)
		if (atomic_compare_exchange_weak_explicit(&b->refs, &r, r - 1, memory_order_release,
		                                          memory_order_relaxed))
			return;
	pthread_mutex_lock(&tab.mu);
	/* acq_rel: the last holder sees every other holder's reads done.  A
	 * lookup may have taken a reference since the load above. */
	if (atomic_fetch_sub_explicit(&b->refs, 1, memory_order_acq_rel) == 1) {
		for (pp = &tab.b[b->hash & (tab.nb - 1)]; *pp != b; pp = &(*pp)->next)
			;
		*pp = b->next;
		sgi_free(b);
		if (!--tab.n) {
			sgi_free(tab.b);
			tab.b = NULL;
			tab.nb = 0;
		}
	}
	pthread_mutex_unlock(&tab.mu);
}

void sgi_props_load(const struct sgi_props_blk *b, sg_props *out)
{
	sg_props none;
	memset(&none, 0, sizeof none);
	if (!b) {
		*out = none;
		return;
	}
	sgi_props_unpack(out, &none, (const unsigned char *)&b->p);
	out->set = b->p.set; /* unpack keeps base's */
}

uint32_t sgi_props_interned(void)
{
	uint32_t n;
	pthread_mutex_lock(&tab.mu);
	n = tab.n;
	pthread_mutex_unlock(&tab.mu);
	return n;
}
