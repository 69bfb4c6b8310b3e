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
 *   - Grace period: nothing to wait for.  The reclaimer runs after the
 *     writer released the lock; any reader section that could have seen a
 *     superseded version ended before that writer got the lock exclusively,
 *     and rwlock unlock/lock is a happens-before edge TSan sees.
 *
 *   - Keys: a counter under its own mutex, as in the paper (4.3).
 */
#include <pthread.h>
#include <stdlib.h>

#include "sync.h"

struct sg_sync {
	pthread_rwlock_t rw;
};

static pthread_mutex_t key_mtx = PTHREAD_MUTEX_INITIALIZER;
static uint64_t key_counter; /* guarded by key_mtx */

const char *sg_sync_name(void) { return "mutex"; }

int sg_sync_create(struct sg_sync **out)
{
	struct sg_sync *y = calloc(1, sizeof *y);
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

void sg_sync_destroy(struct sg_sync *y)
{
	if (!y)
		return;
	pthread_rwlock_destroy(&y->rw);
	free(y);
}

void sg_sync_write_lock(struct sg_sync *y) { pthread_rwlock_wrlock(&y->rw); }
void sg_sync_write_unlock(struct sg_sync *y) { pthread_rwlock_unlock(&y->rw); }
void sg_sync_read_lock(struct sg_sync *y) { pthread_rwlock_rdlock(&y->rw); }
void sg_sync_read_unlock(struct sg_sync *y) { pthread_rwlock_unlock(&y->rw); }
void sg_sync_grace_period(struct sg_sync *y) { (void)y; }
void sg_sync_thread_offline(struct sg_sync *y) { (void)y; }

uint64_t sg_sync_key_next(struct sg_sync *y)
{
	uint64_t k;
	(void)y;
	pthread_mutex_lock(&key_mtx);
	k = ++key_counter;
	pthread_mutex_unlock(&key_mtx);
	return k;
}
