/*
 * planted_race.c — proves that the TSan annotations of the rcu backend
 * (lib/src/tsan.h: the grace-period edge) do not hide real races.
 *
 * Not part of the normal suite: it must FAIL under ThreadSanitizer.  A
 * reader loops over a node's name inside reader sections while this thread
 * writes into the published version in place — the bug the whole design
 * exists to prevent (versions are immutable once published).  Run with
 * scripts/planted-race, which builds it under TSan and succeeds only if
 * TSan reports the data race.
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>

#include "internal.h"

static sg_scene *s;
static sg_node n;
static atomic_int stop;

static void *reader(void *a)
{
	char buf[SG_NAME_MAX];
	long k = 0;
	(void)a;
	while (!atomic_load(&stop)) {
		sg_read_begin(s);
		sg_node_get_name(s, n, buf, sizeof buf);
		sg_read_end(s);
		k++;
	}
	return (void *)k;
}

int main(void)
{
	pthread_t th;
	int i;
	if (sg_scene_create(NULL, &s) || sg_node_create(s, &n) || sg_node_set_name(s, n, "published"))
		return 2;
	pthread_create(&th, NULL, reader, NULL);
	for (i = 0; i < 200000; i++) {
		/* The planted bug: an in-place write to a published version. */
		struct sgi_node_ver *v = (struct sgi_node_ver *)atomic_load(
			sgi_pool_head(&s->pools[SGI_K_NODE], sgi_handle_idx(n.id)));
		v->ext->name[0] = (char)('a' + i % 26); /* set: the name is set */
	}
	atomic_store(&stop, 1);
	pthread_join(th, NULL);
	sg_scene_destroy(s);
	printf("planted_race: done (under TSan this run must have reported a data race)\n");
	return 0;
}
