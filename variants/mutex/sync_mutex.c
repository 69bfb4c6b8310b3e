/*
 * sync_mutex.c — the baseline backend: the paper's design, with its reader
 * / writer policy enforced by the library.
 *
 * Invariants and why they hold:
 *
 *   - One lock, a writer-preferring pthread rwlock, is both the component
 *     manager's mutex (paper 4.2, 4.4: all writers serialized) and the
 *     reader/writer policy the paper leaves to the application ("scene
 *     graph updates and rendering do not occur simultaneously"): a reader
 *     section holds it shared, a writer holds it exclusive.  So no version
 *     is ever published while a reader section is open, and a reader's
 *     snapshot always equals the newest committed state.
 *
 *   - Writer preference: with glibc's default (reader preference), pipes
 *     whose view stages overlap back to back would starve writers for
 *     ever.  With writer preference a waiting writer stops new reader
 *     sections, so its wait is bounded by the longest open view stage.
 *     That is the cost this policy puts on writers, and what the rcu
 *     backend removes.  Reader sections therefore must not nest across
 *     threads' waits; the core counts nesting per thread and takes the lock
 *     once, so a thread never re-locks shared behind a waiting writer.
 *
 *   - Grace period: take the lock exclusively and give it back, which
 *     returns once every reader section open at the call has ended (the
 *     contract in sync.h).  For versions superseded by a writer this
 *     would be free: any section that could see them ended before that
 *     writer got the lock.  But the reclaimer also unpublishes by itself,
 *     outside the lock: UNLINK stores NULL into a destroyed object's head
 *     and frees the tombstone after "one more grace period" (reclaim.c).
 *     A section that loaded the tombstone just before that store is still
 *     reading it; a grace period that did not wait let the reclaimer free
 *     it under the reader (TSan saw it: test_concurrency's stale lookups).
 *     The reclaimer calls this once per batch, and the critical section is
 *     empty, so writers lose next to nothing.  rwlock unlock/lock is the
 *     happens-before edge TSan sees.
 *
 *   - Frames: a frame is one reader section from its begin to its end
 *     (sgi_sync_frame_exclusive), so that writers never commit while a pipe
 *     renders — the paper's policy, enforced instead of left to the
 *     application.  A writer's wait is therefore bounded by the longest
 *     frame in progress, and a thread inside a frame cannot write.
 *
 *   - Keys (paper 4.3) are not a backend's: the paper's mutex-protected
 *     counter gave way to one atomic shared by every backend
 *     (lib/src/cache_key.c says why).
 */
#include <pthread.h>
#include <stdlib.h>

#include "sync.h"

struct sgi_sync {
	pthread_rwlock_t rw;
};

const char *sgi_sync_name(void) { return "mutex"; }

int sgi_sync_create(struct sgi_sync **out)
{
	struct sgi_sync *y = calloc(1, sizeof *y);
	pthread_rwlockattr_t a;
	if (!y)
		return -1;
	pthread_rwlockattr_init(&a);
	pthread_rwlockattr_setkind_np(&a, PTHREAD_RWLOCK_PREFER_WRITER_NONRECURSIVE_NP);
	if (pthread_rwlock_init(&y->rw, &a) != 0) {
		pthread_rwlockattr_destroy(&a);
		free(y);
		return -1;
	}
	pthread_rwlockattr_destroy(&a);
	*out = y;
	return 0;
}

void sgi_sync_destroy(struct sgi_sync *y)
{
	if (!y)
		return;
	pthread_rwlock_destroy(&y->rw);
	free(y);
}

void sgi_sync_write_lock(struct sgi_sync *y) { pthread_rwlock_wrlock(&y->rw); }
void sgi_sync_write_unlock(struct sgi_sync *y) { pthread_rwlock_unlock(&y->rw); }
void sgi_sync_read_lock(struct sgi_sync *y) { pthread_rwlock_rdlock(&y->rw); }
void sgi_sync_read_unlock(struct sgi_sync *y) { pthread_rwlock_unlock(&y->rw); }
void sgi_sync_grace_period(struct sgi_sync *y)
{
	/* Waits out every open reader section (see the header comment). */
	pthread_rwlock_wrlock(&y->rw);
	pthread_rwlock_unlock(&y->rw);
}
int sgi_sync_frame_exclusive(void) { return 1; }
void sgi_sync_thread_offline(struct sgi_sync *y) { (void)y; }
