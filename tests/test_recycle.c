/*
 * test_recycle.c — the recycle bins (lib/src/recycle.h): a block put back
 * is the next one got, a full bin frees, the fault injector still fails a
 * get from a full bin, and threads that get, write, check and put blocks
 * at full rate never hold one block at once (which a pop that lost to an
 * ABA would hand out twice: the pattern check, or TSan, sees it).  And the
 * node versions' bin, the free list of their arena (slab.h): blocks on 128
 * bytes, no cap, chunks unmapped only when no block is live, even while
 * other threads get and put blocks.
 */
#include "sgt.h"
#include "fault.h"
#include "recycle.h"
#include "slab.h"

#define BYTES 200 /* not a size the library gives this bin: this process only */
#define BIN SGI_BIN_IDS_LEAF

static void test_lifo_and_cap(void **state)
{
	void *b[SGI_RECYCLE_CAP + 8];
	void *p;
	int i;
	(void)state;
	sgi_recycle_drain();
	assert_int_equal(sgi_recycle_held(BIN), 0);
	assert_non_null(p = sgi_recycle_get(BIN, BYTES));
	memset(p, 0x5a, BYTES);
	sgi_recycle_put(BIN, p, BYTES);
	assert_int_equal(sgi_recycle_held(BIN), 1);
	assert_ptr_equal(sgi_recycle_get(BIN, BYTES), p);
	assert_int_equal(sgi_recycle_held(BIN), 0);
	sgi_recycle_put(BIN, p, BYTES);
	/* A full bin keeps its cap and frees the rest (LeakSanitizer and
	 * valgrind see the frees). */
	for (i = 0; i < SGI_RECYCLE_CAP + 8; i++)
		assert_non_null(b[i] = sgi_recycle_get(BIN, BYTES));
	for (i = 0; i < SGI_RECYCLE_CAP + 8; i++)
		sgi_recycle_put(BIN, b[i], BYTES);
	assert_int_equal(sgi_recycle_held(BIN), SGI_RECYCLE_CAP);
	sgi_recycle_drain();
	assert_int_equal(sgi_recycle_held(BIN), 0);
}

static void test_fault_on_a_hit(void **state)
{
	void *p;
	(void)state;
	assert_non_null(p = sgi_recycle_get(BIN, BYTES));
	sgi_recycle_put(BIN, p, BYTES);
	/* The injector counts every get, so that a fault-injected test fails
	 * the same allocations whatever the bins hold. */
	sgi_fault_fail_after(0);
	assert_null(sgi_recycle_get(BIN, BYTES));
	assert_int_equal(sgi_fault_hits(), 1);
	sgi_fault_fail_after(-1);
	assert_int_equal(sgi_recycle_held(BIN), 1); /* the failed get took nothing */
	assert_ptr_equal(sgi_recycle_get(BIN, BYTES), p);
	sgi_recycle_put(BIN, p, BYTES);
	sgi_recycle_drain();
}

#define THREADS 4
#define HOLD 3 /* blocks a thread holds at once */

static _Atomic int stop;
static atomic_long rounds;
static enum sgi_bin churn_bin; /* set before the threads start */
static size_t churn_bytes;

static void *churn(void *arg)
{
	unsigned char tag = (unsigned char)(uintptr_t)arg;
	long n = 0;
	while (!atomic_load(&stop)) {
		unsigned char *h[HOLD];
		int i, j;
		for (i = 0; i < HOLD; i++) {
			h[i] = sgi_recycle_get(churn_bin, churn_bytes);
			TCHECK(h[i] != NULL, "get failed");
			if (!h[i])
				return NULL;
			memset(h[i], tag, churn_bytes);
		}
		for (i = 0; i < HOLD; i++)
			for (j = 0; j < (int)churn_bytes; j++)
				if (h[i][j] != tag) {
					TCHECK(0, "block %p held by two threads (byte %d: %d, mine %d)", (void *)h[i], j,
					       h[i][j], tag);
					break;
				}
		for (i = 0; i < HOLD; i++)
			sgi_recycle_put(churn_bin, h[i], churn_bytes);
		/* One thread empties the bins now and then, as a scene's
		 * destruction does while other scenes' writers go on. */
		if (tag == 1 && ++n % 512 == 0)
			sgi_recycle_drain();
		atomic_fetch_add(&rounds, 1);
	}
	return NULL;
}

static void run_churn(enum sgi_bin b, size_t bytes)
{
	pthread_t t[THREADS];
	double end = sgt_now() + sgt_seconds(1.0);
	int i;
	churn_bin = b;
	churn_bytes = bytes;
	atomic_store(&stop, 0);
	atomic_store(&rounds, 0);
	for (i = 0; i < THREADS; i++)
		assert_int_equal(pthread_create(&t[i], NULL, churn, (void *)(uintptr_t)(i + 1)), 0);
	while (sgt_now() < end)
		sgt_sleep_ms(10);
	atomic_store(&stop, 1);
	for (i = 0; i < THREADS; i++)
		pthread_join(t[i], NULL);
	assert_no_thread_failures();
	print_message("%ld rounds of %d blocks on %d threads\n", atomic_load(&rounds), HOLD, THREADS);
	assert_true(atomic_load(&rounds) > 1000);
}

static void test_threads(void **state)
{
	(void)state;
	run_churn(BIN, BYTES);
	assert_true(sgi_recycle_held(BIN) <= SGI_RECYCLE_CAP);
	sgi_recycle_drain();
	assert_int_equal(sgi_recycle_held(BIN), 0);
}

#define VER SGI_BIN_NODE_VER
#define VBYTES SGI_SLAB_BLOCK

static sg_arena_stats arena(void)
{
	sg_arena_stats a;
	sg_arena_stats_get(&a);
	return a;
}

static void test_arena_blocks(void **state)
{
	void *b[SGI_RECYCLE_CAP + 8];
	unsigned char *p, *q;
	int i, j;
	(void)state;
	sgi_recycle_drain();
	/* This process has no scene: nothing is live, nothing mapped. */
	assert_int_equal(arena().mapped, 0);
	assert_int_equal(arena().used, 0);
	assert_non_null(p = sgi_recycle_get(VER, VBYTES));
	assert_non_null(q = sgi_recycle_get(VER, VBYTES));
	assert_int_equal((uintptr_t)p % SGI_SLAB_BLOCK, 0);
	assert_int_equal((uintptr_t)q % SGI_SLAB_BLOCK, 0);
	assert_true(q == p + SGI_SLAB_BLOCK); /* carved in order: traversal order for a built scene */
	for (j = 0; j < (int)VBYTES; j++)
		assert_int_equal(p[j], 0);
	assert_int_equal(arena().mapped, SGI_SLAB_CHUNK);
	assert_int_equal(arena().used, 2 * SGI_SLAB_BLOCK);
	/* One block out: the arena stays, and the block with it. */
	sgi_recycle_put(VER, q, VBYTES);
	sgi_recycle_drain();
	assert_int_equal(arena().mapped, SGI_SLAB_CHUNK);
	assert_int_equal(arena().used, SGI_SLAB_BLOCK);
	memset(p, 0x5a, VBYTES);
	assert_ptr_equal(sgi_recycle_get(VER, VBYTES), q); /* the bin kept it */
	sgi_recycle_put(VER, q, VBYTES);
	sgi_recycle_put(VER, p, VBYTES);
	/* No cap: the bin is the arena's free list. */
	for (i = 0; i < SGI_RECYCLE_CAP + 8; i++)
		assert_non_null(b[i] = sgi_recycle_get(VER, VBYTES));
	for (i = 0; i < SGI_RECYCLE_CAP + 8; i++)
		sgi_recycle_put(VER, b[i], VBYTES);
	assert_int_equal(sgi_recycle_held(VER), SGI_RECYCLE_CAP + 8);
	assert_int_equal(arena().used, 0);
	/* Nothing live: the drain unmaps. */
	sgi_recycle_drain();
	assert_int_equal(sgi_recycle_held(VER), 0);
	assert_int_equal(arena().mapped, 0);
}

static void test_arena_chunks_and_faults(void **state)
{
	const long per = SGI_SLAB_CHUNK / SGI_SLAB_BLOCK - 1; /* a chunk's first block is its header */
	void **b = test_malloc((size_t)(per + 2) * sizeof *b);
	long i;
	(void)state;
	sgi_recycle_drain();
	for (i = 0; i < per + 2; i++)
		assert_non_null(b[i] = sgi_recycle_get(VER, VBYTES));
	assert_int_equal(arena().mapped, 2 * SGI_SLAB_CHUNK);
	assert_int_equal((uintptr_t)b[per] % SGI_SLAB_CHUNK, SGI_SLAB_BLOCK); /* a new chunk, on 2 MiB */
	/* A failed carve takes nothing and counts nothing live. */
	sgi_fault_fail_after(0);
	assert_null(sgi_recycle_get(VER, VBYTES));
	assert_int_equal(sgi_fault_hits(), 1);
	sgi_fault_fail_after(-1);
	assert_int_equal(arena().used, (size_t)(per + 2) * SGI_SLAB_BLOCK);
	/* A failed hit puts the block back, counted as before. */
	sgi_recycle_put(VER, b[0], VBYTES);
	sgi_fault_fail_after(0);
	assert_null(sgi_recycle_get(VER, VBYTES));
	sgi_fault_fail_after(-1);
	assert_int_equal(sgi_recycle_held(VER), 1);
	for (i = 1; i < per + 2; i++)
		sgi_recycle_put(VER, b[i], VBYTES);
	sgi_recycle_drain();
	assert_int_equal(arena().mapped, 0);
	assert_int_equal(arena().used, 0);
	test_free(b);
}

/* Threads get and put versions while one drains: a drain must never unmap
 * a chunk under a block a thread holds (the pattern check, ASan or a
 * fault would see it). */
static void test_arena_threads(void **state)
{
	(void)state;
	run_churn(VER, VBYTES);
	assert_int_equal(arena().used, 0);
	sgi_recycle_drain();
	assert_int_equal(sgi_recycle_held(VER), 0);
	assert_int_equal(arena().mapped, 0);
}

/* A scene's versions are the arena's; its destruction, the last scene's,
 * gives the chunks back. */
static void test_arena_scene(void **state)
{
	sg_scene *s;
	sg_node n[64];
	int i;
	(void)state;
	sgi_recycle_drain();
	assert_int_equal(arena().mapped, 0);
	assert_int_equal(sg_scene_create(NULL, &s), SG_OK);
	for (i = 0; i < 64; i++)
		assert_int_equal(sg_node_create(s, &n[i]), SG_OK);
	assert_true(arena().used >= 64 * SGI_SLAB_BLOCK);
	assert_true(arena().mapped >= SGI_SLAB_CHUNK);
	assert_int_equal(sg_scene_destroy(s), SG_OK);
	assert_int_equal(arena().used, 0);
	assert_int_equal(arena().mapped, 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lifo_and_cap),
		cmocka_unit_test(test_fault_on_a_hit),
		cmocka_unit_test(test_threads),
		cmocka_unit_test(test_arena_blocks),
		cmocka_unit_test(test_arena_chunks_and_faults),
		cmocka_unit_test(test_arena_threads),
		cmocka_unit_test(test_arena_scene),
	};
	return cmocka_run_group_tests_name("recycle", tests, NULL, NULL);
}
