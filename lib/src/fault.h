/*
 * fault.h — allocation-failure injection for tests (SQLite's approach).
 * Not part of the public API; tests include it from lib/src.
 */
#ifndef SGI_FAULT_H
#define SGI_FAULT_H
/* The n-th allocation from now (0 = the next) fails; -1 turns it off. */
void sgi_fault_fail_after(long n);
/* How many allocations failed since the last sgi_fault_fail_after. */
long sgi_fault_hits(void);
/* The allocation point itself: nonzero when this allocation is to fail
 * (for allocators of the library's own, recycle.c). */
int sgi_fault_due(void);
#endif
