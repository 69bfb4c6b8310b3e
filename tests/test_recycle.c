/*
 * test_recycle.c — the recycle bins (lib/src/recycle.h): a block put back
 * is the next one got, a full bin frees, the fault injector still fails a
 * get from a full bin, and threads that get, write, check and put blocks
 * at full rate never hold one block at once (which a pop that lost to an
 * ABA would hand out twice: the pattern check, or TSan, sees it).
 */
#include "sgt.h"
#include "fault.h"
#include "recycle.h"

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

static void *churn(void *arg)
{
	unsigned char tag = (unsigned char)(uintptr_t)arg;
	long n = 0;
	while (!atomic_load(&stop)) {
		unsigned char *h[HOLD];
		int i, j;
		for (i = 0; i < HOLD; i++) {
			h[i] = sgi_recycle_get(BIN, BYTES);
			TCHECK(h[i] != NULL, "get failed");
			if (!h[i])
				return NULL;
			memset(h[i], tag, BYTES);
		}
		for (i = 0; i < HOLD; i++)
			for (j = 0; j < BYTES; j++)
				if (h[i][j] != tag) {
					TCHECK(0, "block %p held by two threads (byte %d: %d, mine %d)", (void *)h[i], j,
					       h[i][j], tag);
					break;
				}
		for (i = 0; i < HOLD; i++)
			sgi_recycle_put(BIN, h[i], BYTES);
		/* One thread empties the bins now and then, as a scene's
		 * destruction does while other scenes' writers go on. */
		if (tag == 1 && ++n % 512 == 0)
			sgi_recycle_drain();
		atomic_fetch_add(&rounds, 1);
	}
	return NULL;
}

static void test_threads(void **state)
{
	pthread_t t[THREADS];
	double end = sgt_now() + sgt_seconds(1.0);
	int i;
	(void)state;
	atomic_store(&stop, 0);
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
	assert_true(sgi_recycle_held(BIN) <= SGI_RECYCLE_CAP);
	sgi_recycle_drain();
	assert_int_equal(sgi_recycle_held(BIN), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lifo_and_cap),
		cmocka_unit_test(test_fault_on_a_hit),
		cmocka_unit_test(test_threads),
	};
	return cmocka_run_group_tests_name("recycle", tests, NULL, NULL);
}
