/*
 * malloc_tune.h — the library's one process setting (sg/pipe.h, "Memory"),
 * shared with bench/floor.c so that the hand-written floor runs with
 * exactly what a library program gets.
 */
#ifndef SGI_MALLOC_TUNE_H
#define SGI_MALLOC_TUNE_H

#include "sg/pipe.h"

/* Sets the trim threshold once per process unless c, SG_MALLOC_TUNE=0 or
 * GLIBC_TUNABLES say otherwise.  Any thread. */
void sgi_malloc_tune(const sg_pipe_config *c);

#endif
