/*
 * recycle.c — the bins of recycle.h: one Treiber stack each.
 *
 * Invariant (why the pop is safe without tags or hazard pointers): a
 * block in a bin is reachable only from the stack, and only the holder of
 * the bin's pop lock removes blocks.  So while the holder reads top's
 * next, top stays in the stack and its next does not change (a pusher
 * writes next only before it publishes the block); if top is not the same
 * block at the compare-and-swap, the swap fails and the pop reads again.
 * The classic ABA (another popper taking top, and its next, away and
 * pushing top back) needs a second popper, which the lock excludes.  A
 * pusher that loses its race to a pop and a push of the same block only
 * links to that block, which is the top again: ABA is harmless on the push
 * side.  Pops only try the lock: a busy bin is a miss (malloc), never a
 * wait.
 *
 * Memory order: a push is a release, a pop an acquire, so whatever the
 * freeing thread did with the block (the reclaimer reading a version)
 * happens before the popping thread writes it again.
 *
 * Under AddressSanitizer a block in a bin is poisoned past its link, so
 * that a use after free of a recycled block still reports as one.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "recycle.h"
#include "fault.h"
#include "asan.h"
#include "slab.h"

struct item {
	struct item *next;
};

struct bin {
	_Atomic(struct item *) top;
	atomic_long count; /* blocks in it, plus places taken by puts in flight */
	pthread_mutex_t pop;
};

#define BIN {NULL, 0, PTHREAD_MUTEX_INITIALIZER}
static struct bin bins[SGI_BIN_COUNT] = {BIN, BIN, BIN, BIN, BIN};
_Static_assert(SGI_BIN_COUNT == 5, "one initializer per bin");

/* Node versions live in the arena (slab.h), whose free list this bin is:
 * no cap, nothing to free(). */
static int slabbed(enum sgi_bin b) { return b == SGI_BIN_NODE_VER; }

void *sgi_recycle_get(enum sgi_bin b, size_t bytes)
{
	struct bin *x = &bins[b];
	struct item *h = NULL;
	/* Relaxed peek: an empty bin costs neither the lock nor a fence. */
	if (atomic_load_explicit(&x->top, memory_order_relaxed) && pthread_mutex_trylock(&x->pop) == 0) {
		/* Acquire, on success and failure alike: pairs with the push
		 * that published the block whose next is read. */
		h = atomic_load_explicit(&x->top, memory_order_acquire);
		while (h && !atomic_compare_exchange_weak_explicit(&x->top, &h, h->next, memory_order_acquire,
		                                                   memory_order_acquire))
			;
		/* Under the pop lock, which a release of the arena holds. */
		if (h && slabbed(b))
			sgi_slab_hold();
		pthread_mutex_unlock(&x->pop);
	}
	/* A miss is an allocation of util.c's or the arena's, which the
	 * injector counts. */
	if (!h)
		return slabbed(b) ? sgi_slab_carve() : sgi_malloc(bytes);
	atomic_fetch_sub_explicit(&x->count, 1, memory_order_relaxed);
	SGI_UNPOISON((char *)h + sizeof *h, bytes - sizeof *h);
	/* So is a hit: a fault-injected test fails the same calls whatever
	 * the bins hold.  The block goes back as it came. */
	if (sgi_fault_due()) {
		sgi_recycle_put(b, h, bytes);
		return NULL;
	}
	return h;
}

void sgi_recycle_put(enum sgi_bin b, void *p, size_t bytes)
{
	struct bin *x = &bins[b];
	struct item *it = p, *h;
	if (!p)
		return;
	/* A place is taken before the block goes in, so that the bin never
	 * holds more than the cap, however many threads put at once. */
	if (atomic_fetch_add_explicit(&x->count, 1, memory_order_relaxed) >= SGI_RECYCLE_CAP && !slabbed(b)) {
		atomic_fetch_sub_explicit(&x->count, 1, memory_order_relaxed);
		free(p);
		return;
	}
#ifdef SGI_ASAN
	/* LeakSanitizer scans the arena: a freed version's stale pointers
	 * would keep what they point at "reachable". */
	if (slabbed(b))
		memset(p, 0, bytes);
#endif
	SGI_POISON((char *)p + sizeof *it, bytes - sizeof *it);
	h = atomic_load_explicit(&x->top, memory_order_relaxed);
	do
		it->next = h;
	/* Release: the block's last reads and its link before it is seen. */
	while (!atomic_compare_exchange_weak_explicit(&x->top, &h, it, memory_order_release, memory_order_relaxed));
	if (slabbed(b))
		sgi_slab_drop();
}

/* The arena's release lets go of the bin's blocks (its chunks go). */
static void forget(void *arg)
{
	struct bin *x = arg;
	atomic_store_explicit(&x->top, NULL, memory_order_relaxed);
	atomic_store_explicit(&x->count, 0, memory_order_relaxed);
}

void sgi_recycle_drain(void)
{
	int b;
	for (b = 0; b < SGI_BIN_COUNT; b++) {
		struct bin *x = &bins[b];
		struct item *h, *next;
		if (slabbed(b)) {
			/* Its blocks stay while any is live: they are the arena's. */
			pthread_mutex_lock(&x->pop);
			sgi_slab_release_idle(forget, x);
			pthread_mutex_unlock(&x->pop);
			continue;
		}
		pthread_mutex_lock(&x->pop);
		/* Acquire: as a pop's, for every block taken at once. */
		h = atomic_exchange_explicit(&x->top, NULL, memory_order_acquire);
		pthread_mutex_unlock(&x->pop);
		for (; h; h = next) {
			next = h->next;
			atomic_fetch_sub_explicit(&x->count, 1, memory_order_relaxed);
			free(h); /* free() takes poisoned blocks back whole */
		}
	}
}

long sgi_recycle_held(enum sgi_bin b) { return atomic_load_explicit(&bins[b].count, memory_order_relaxed); }
