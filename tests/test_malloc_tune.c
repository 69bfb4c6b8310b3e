/*
 * test_malloc_tune — the library's one process setting (sg/pipe.h,
 * "Memory"): after the first pipe, memory freed at the top of the heap is
 * kept (the trim threshold is 64 MiB), unless the pipe's config, the
 * environment (SG_MALLOC_TUNE=0) or GLIBC_TUNABLES says otherwise.
 *
 *   test_malloc_tune kept|trimmed [--keep-malloc]
 *
 * Frees 48 MiB of 64 KiB blocks (below every mmap threshold, so in the main
 * heap) and reads how much of it the heap still holds.  glibc's dynamic
 * trim threshold is at most 64 MiB and, with no large mmap'ed block freed
 * yet, 128 KiB: without the setting the heap shrinks.  Not run under the
 * sanitizers, whose allocators are not glibc's.
 */
#include <malloc.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sg/sg.h"

#define NBLK 768
#define BLK (64 << 10)

int main(int argc, char **argv)
{
	static void *blk[NBLK];
	sg_scene *s;
	sg_pipe *p;
	sg_pipe_config c;
	size_t before, after;
	int i, want_kept;

	if (argc < 2 || (strcmp(argv[1], "kept") && strcmp(argv[1], "trimmed"))) {
		fprintf(stderr, "usage: test_malloc_tune kept|trimmed [--keep-malloc]\n");
		return 2;
	}
	want_kept = !strcmp(argv[1], "kept");
	if (sg_scene_create(NULL, &s)) {
		fprintf(stderr, "scene: %s\n", sg_errmsg());
		return 1;
	}
	sg_pipe_config_default(&c, 16, 16);
	c.keep_malloc = argc > 2 && !strcmp(argv[2], "--keep-malloc");
	if (sg_pipe_create(s, &c, &p)) {
		fprintf(stderr, "pipe: %s\n", sg_errmsg());
		return 1;
	}
	for (i = 0; i < NBLK; i++)
		if (!(blk[i] = malloc(BLK)))
			return 1;
	for (i = 0; i < NBLK; i++)
		memset(blk[i], 1, BLK);
	before = mallinfo2().arena;
	for (i = NBLK - 1; i >= 0; i--)
		free(blk[i]);
	after = mallinfo2().arena;
	printf("main heap: %zu MiB before the frees, %zu MiB after (want %s)\n", before >> 20, after >> 20,
	       argv[1]);
	sg_pipe_destroy(p);
	sg_scene_destroy(s);
	if (before < (size_t)NBLK * BLK) {
		fprintf(stderr, "the blocks did not come from the main heap\n");
		return 1;
	}
	/* Kept: nearly all of it; trimmed: most of it given back. */
	if (want_kept ? after < before - (8u << 20) : after > before - (40u << 20)) {
		fprintf(stderr, "FAIL: the heap was %s\n", want_kept ? "trimmed" : "kept");
		return 1;
	}
	return 0;
}
