/*
 * slab.c — the node versions' arena of slab.h.
 *
 * Invariant (why a chunk is never unmapped under a block in use): `live`
 * counts the blocks outside the bin, and every way out of the bin or the
 * arena counts first.  A carve counts under the arena's lock; a pop from
 * the bin counts under the bin's pop lock (recycle.c); a put counts down
 * only after its push.  sgi_slab_release_idle runs with both locks held,
 * so no carve or pop is half done, and it reads live with acquire: zero
 * means every block handed out is back in the bin (each push happened
 * before its count-down) or was never carved.  A get that meets the held
 * pop lock misses and waits for the arena's lock, then carves from a new
 * chunk.
 *
 * Memory order: the counts are relaxed where a lock orders them (carve,
 * pop) and release where none does (the count-down after a push), paired
 * with the acquire load of the release.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <sys/mman.h>

#include "slab.h"
#include "asan.h"
#include "fault.h"

/* A chunk's first block is its header: the list of mapped chunks. */
struct chunk {
	struct chunk *next;
};

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static struct chunk *chunks;    /* under lock */
static char *cur, *end;         /* the chunk carved now, under lock */
static _Atomic size_t mapped;   /* written under lock, read without it */
static atomic_long live;

_Static_assert(SGI_SLAB_CHUNK % SGI_SLAB_BLOCK == 0, "whole blocks per chunk");
_Static_assert(sizeof(struct chunk) <= SGI_SLAB_BLOCK, "a header fits a block");

/* Maps twice the size and trims, so the chunk starts on 2 MiB: a huge page
 * needs the alignment, and the kernel gives none. */
static char *chunk_map(void)
{
	size_t n = SGI_SLAB_CHUNK;
	char *m = mmap(NULL, 2 * n, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
	char *a;
	if (m == MAP_FAILED)
		return NULL;
	a = (char *)(((uintptr_t)m + n - 1) & ~(uintptr_t)(n - 1));
	if (a > m)
		munmap(m, (size_t)(a - m));
	if (a + n < m + 2 * n)
		munmap(a + n, (size_t)(m + 2 * n - (a + n)));
	/* Advice only: without THP (or with it off) the chunk is 4 KiB pages. */
	(void)madvise(a, n, MADV_HUGEPAGE);
	SGI_LSAN_ROOT(a, n);
	SGI_POISON(a, n);
	return a;
}

void *sgi_slab_carve(void)
{
	void *p = NULL;
	if (sgi_fault_due())
		return NULL;
	pthread_mutex_lock(&lock);
	if (cur == end) {
		char *a = chunk_map();
		if (a) {
			struct chunk *c = (struct chunk *)a;
			SGI_UNPOISON(c, sizeof *c);
			c->next = chunks;
			chunks = c;
			atomic_fetch_add_explicit(&mapped, SGI_SLAB_CHUNK, memory_order_relaxed);
			cur = a + SGI_SLAB_BLOCK;
			end = a + SGI_SLAB_CHUNK;
		}
	}
	if (cur != end) {
		p = cur;
		cur += SGI_SLAB_BLOCK;
		SGI_UNPOISON(p, SGI_SLAB_BLOCK);
		/* Relaxed: the lock orders it against a release. */
		atomic_fetch_add_explicit(&live, 1, memory_order_relaxed);
	}
	pthread_mutex_unlock(&lock);
	return p;
}

/* Relaxed: the caller's pop lock orders it against a release. */
void sgi_slab_hold(void) { atomic_fetch_add_explicit(&live, 1, memory_order_relaxed); }

/* Release: the push before it happens before a release that reads zero. */
void sgi_slab_drop(void) { atomic_fetch_sub_explicit(&live, 1, memory_order_release); }

int sgi_slab_release_idle(void (*forget)(void *), void *arg)
{
	struct chunk *c, *next;
	pthread_mutex_lock(&lock);
	/* Acquire: pairs with every count-down's release. */
	if (atomic_load_explicit(&live, memory_order_acquire) != 0 || !chunks) {
		pthread_mutex_unlock(&lock);
		return 0;
	}
	forget(arg);
	for (c = chunks; c; c = next) {
		next = c->next;
		/* The range may be mapped again by anyone: no poison stays. */
		SGI_UNPOISON(c, SGI_SLAB_CHUNK);
		SGI_LSAN_UNROOT(c, SGI_SLAB_CHUNK);
		munmap(c, SGI_SLAB_CHUNK);
	}
	chunks = NULL;
	cur = end = NULL;
	atomic_store_explicit(&mapped, 0, memory_order_relaxed);
	pthread_mutex_unlock(&lock);
	return 1;
}

size_t sgi_slab_mapped(void) { return atomic_load_explicit(&mapped, memory_order_relaxed); }

size_t sgi_slab_used(void)
{
	long n = atomic_load_explicit(&live, memory_order_relaxed);
	return n > 0 ? (size_t)n * SGI_SLAB_BLOCK : 0;
}
