/*
 * malloc_tune.c — the one process setting the library makes (sg/pipe.h,
 * "Memory"): a fixed malloc trim threshold, set at the first pipe.
 *
 * llvmpipe allocates and frees some 10 MB of scratch (binning and tile
 * buffers) every frame.  glibc's default trim threshold is dynamic and
 * small, so every free hands that memory back to the kernel and the next
 * frame page-faults it in again: measured here with bench/plain, the
 * benchmark scene at 10k leaves, 800x600, 100 frames, 278k-319k minor page
 * faults without and 16k-17k with a threshold of 16 MiB or more (8 MiB:
 * 207k; 4 MiB: 208k), and frames 3-4x slower without on the machines of
 * issue 17.  Any one of glibc's trim threshold, mmap threshold or top pad
 * has the effect; the trim threshold is the smallest change: it bounds the
 * free memory an arena keeps at its top, and touches nothing else but the
 * one side effect every fixed threshold has, that glibc stops moving its
 * mmap threshold (allocations of 128 KiB and more stay mmap'ed).
 */
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "malloc_tune.h"

/* Four times the knee measured above, for larger images and several pipes. */
#define SGI_TRIM_THRESHOLD (64 << 20)

static atomic_int tuned;

void sgi_malloc_tune(const sg_pipe_config *c)
{
	const char *env = getenv("SG_MALLOC_TUNE"), *tun = getenv("GLIBC_TUNABLES");
	if (c->keep_malloc || (env && !strcmp(env, "0")))
		return;
	/* A user who tunes malloc through glibc's own variable keeps it. */
	if (tun && strstr(tun, "glibc.malloc."))
		return;
	if (atomic_exchange(&tuned, 1))
		return;
#ifdef __GLIBC__
	mallopt(M_TRIM_THRESHOLD, SGI_TRIM_THRESHOLD);
#endif
}
