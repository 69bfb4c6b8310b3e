/*
 * sync_rcu.c — the RCU backend on liburcu (memb flavour).
 *
 * Invariants and why they hold:
 *
 *   - Writers serialize among themselves on one pthread mutex and nothing
 *     else: they never wait for a reader.  Publication and snapshot reads
 *     are the core's C11 atomics (store-release of a slot's head and of the
 *     commit number, load-acquire by readers), so a reader that sees a
 *     version also sees its initialization — in the C11 model, which TSan
 *     checks, rather than through liburcu's volatile stores, which it
 *     cannot (shared/notes: tsan-liburcu-ck).
 *
 *   - A reader section is an RCU read-side critical section.  The
 *     reclaimer's grace period is synchronize_rcu(): when it returns, every
 *     section that was open when it began has ended, so nothing reached
 *     through chains in such a section is still in use.  liburcu does this
 *     in an uninstrumented library, so under TSan each reader releases a
 *     token just before rcu_read_unlock and the reclaimer acquires it after
 *     synchronize_rcu — the real edge, taught to TSan.  The token only
 *     orders reader sections before frees of versions; no other data of
 *     the project goes through it.
 *
 *   - Registration: memb needs each reader thread registered.  Threads are
 *     registered lazily at their first section and unregistered by a
 *     pthread key destructor when they exit (or by thread_offline), so any
 *     thread may read without ceremony (variants/common/thread_reg.c, shared
 *     with the epoch backend).
 *
 * Flavour: memb (membarrier-based) — readers pay no fence, threads need no
 * quiescent-state calls (qsbr would force the application to announce
 * them), and bp's per-section registration check is dearer.  The
 * measurement is in docs/rcu.md.
 */
#include <pthread.h>
#include <stdlib.h>
#include <urcu.h>

#include "../common/thread_reg.h"
#include "sync.h"
#include "tsan.h"

static char gp_token; /* TSan's name for the grace-period edge: see above */

/* thread_reg.c's hooks.  liburcu keeps the registration in its own TLS,
 * so the token only says "registered". */
void *sgi_backend_thread_register(void)
{
	rcu_register_thread();
	return (void *)1;
}

void sgi_backend_thread_unregister(void *token)
{
	(void)token;
	rcu_unregister_thread();
}

const char *sgi_sync_name(void) { return "rcu"; }

/* sgi_sync_create/destroy and the writer lock: variants/common/writer_mutex.c. */

void sgi_sync_read_lock(struct sgi_sync *y)
{
	(void)y;
	sgi_thread_reg_self();
	rcu_read_lock();
}

void sgi_sync_read_unlock(struct sgi_sync *y)
{
	(void)y;
	/* Before the unlock: after it, the reclaimer may already be past the
	 * grace period and TSan would not order our reads before its frees. */
	sgi_tsan_release(&gp_token);
	rcu_read_unlock();
}

void sgi_sync_grace_period(struct sgi_sync *y)
{
	(void)y;
	synchronize_rcu();
	sgi_tsan_acquire(&gp_token);
}
