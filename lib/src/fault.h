/*
 * fault.h — allocation-failure injection for tests (SQLite's approach).
 * Not part of the public API; tests include it from lib/src.
 */
#ifndef SG_FAULT_H
#define SG_FAULT_H
/* The n-th allocation from now (0 = the next) fails; -1 turns it off. */
void sg_fault_fail_after(long n);
/* How many allocations failed since the last sg_fault_fail_after. */
long sg_fault_hits(void);
#endif
