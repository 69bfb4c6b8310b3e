/*
 * fatal.h — the one way the library stops the process.
 *
 * Only for a broken internal invariant or a resource the design assumes
 * cannot fail at that point (a reader section has no error path): never
 * for a caller's mistake, which gets a status code and sg_errmsg().
 * Included by the backends too (variants/), which have no other
 * dependency on the core.
 */
#ifndef SGI_FATAL_H
#define SGI_FATAL_H

/* Writes "sg: <what>" to stderr and aborts (a core dump shows where). */
_Noreturn void sgi_fatal(const char *what);

#endif
