/*
 * edits.h — sgbench's `edits` scenario (edits.c).
 */
#ifndef EDITS_H
#define EDITS_H

#include "sg/sg.h"

/* One JSON line per K = kmin, 10 kmin, ... <= kmax on stdout; 0 on success. */
int edits_run(long kmin, long kmax, int reps, const char *const *tags, int ntags);

#endif
