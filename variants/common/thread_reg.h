/*
 * thread_reg.h — what the backends built on a reclamation library (rcu,
 * epoch) share: lazy per-thread registration undone at thread exit.
 * Compiled into the library by the backend.cmake of each backend that uses
 * it (at most one backend is linked, so the helper's one pthread key
 * belongs to that backend).
 *
 * Registration.  Such libraries need every reader thread registered before
 * its first section (liburcu's rcu_register_thread, ck_epoch's records),
 * and the core lets any thread read without ceremony.  So the backend asks
 * sgi_thread_reg_self() at each outermost section: the first call in a
 * thread runs the backend's sgi_backend_thread_register() and keeps its
 * token in a pthread key; the key's destructor runs
 * sgi_backend_thread_unregister(token) when the thread exits, and
 * sgi_thread_reg_offline() does it early (sgi_sync_thread_offline).  A thread
 * that reads again after going offline registers again.  The key is only
 * ever touched by its own thread, so it needs no ordering.
 */
#ifndef SGI_THREAD_REG_H
#define SGI_THREAD_REG_H

/*
 * Defined by the backend.  register: registers the calling thread, returns
 * its token (never NULL: the key holds NULL for "not registered").
 * unregister: undoes it, in the same thread, outside any reader section.
 */
void *sgi_backend_thread_register(void);
void sgi_backend_thread_unregister(void *token);

/* The calling thread's token; registers it first if needed. */
void *sgi_thread_reg_self(void);

/* Unregisters the calling thread now if it is registered. */
void sgi_thread_reg_offline(void);

#endif
