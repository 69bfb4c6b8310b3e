/*
 * writer_mutex.c — the per-scene state of the backends whose writers
 * serialize on one mutex and nothing else (rcu, epoch): their readers
 * never take it, so it orders writers among themselves only.  Also what
 * follows from that for every such backend: frames are not exclusive, and
 * thread registration is the shared helper's (thread_reg.h).
 * Compiled in by each such backend's backend.cmake.
 */
#include <pthread.h>
#include <stdlib.h>

#include "sync.h"
#include "thread_reg.h"

struct sgi_sync {
	pthread_mutex_t wlock;
};

int sgi_sync_create(struct sgi_sync **out)
{
	struct sgi_sync *y = calloc(1, sizeof *y);
	if (!y)
		return -1;
	if (pthread_mutex_init(&y->wlock, NULL) != 0) {
		free(y);
		return -1;
	}
	*out = y;
	return 0;
}

void sgi_sync_destroy(struct sgi_sync *y)
{
	if (!y)
		return;
	pthread_mutex_destroy(&y->wlock);
	free(y);
}

void sgi_sync_write_lock(struct sgi_sync *y) { pthread_mutex_lock(&y->wlock); }
void sgi_sync_write_unlock(struct sgi_sync *y) { pthread_mutex_unlock(&y->wlock); }

/* Frames are not reader sections: writers commit while pipes render, and
 * each frame reads the snapshot it took (pins keep it alive). */
int sgi_sync_frame_exclusive(void) { return 0; }

void sgi_sync_thread_offline(struct sgi_sync *y)
{
	(void)y;
	sgi_thread_reg_offline();
}
