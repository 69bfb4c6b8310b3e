/*
 * test_keys.c — context cache keys (paper 4.3) are unique for the life of
 * the process, across scenes, and increase: 4 threads on 2 scenes draw
 * keys by changing primitives' arrays (64 per commit), creating primitives
 * and textures and changing texels, until 1M keys are drawn or the time is
 * up (TSan draws fewer).  All keys are collected, sorted, and checked for
 * duplicates; each thread's keys must also increase commit after commit.
 */
#include "sgt.h"

#define THREADS 4
#define PRIMS 64
#define TARGET 1000000L

struct keyctx {
	sg_scene *scene[2];
	_Atomic long drawn;
	double end;
};

struct drawer {
	struct keyctx *c;
	sg_scene *s;
	int id;
	uint64_t *keys;
	size_t n, cap;
	long order_errors, commits;
	pthread_t th;
};

static void push(struct drawer *d, uint64_t k)
{
	if (d->n == d->cap) {
		d->cap = d->cap ? d->cap * 2 : 65536;
		d->keys = realloc(d->keys, d->cap * sizeof *d->keys);
		if (!d->keys)
			abort();
	}
	d->keys[d->n++] = k;
}

static void *drawer_main(void *arg)
{
	struct drawer *d = arg;
	sg_scene *s = d->s;
	sg_prim p[PRIMS];
	sg_texture t;
	uint32_t texel = 0xffffffffu;
	float pos[3] = {0, 0, 0};
	uint64_t last_max = 0, rng = 77 + (uint64_t)d->id;
	int i;
	TOK(sg_texture_create(s, 1, 1, &texel, SG_COPY, NULL, NULL, &t));
	TOK(sg_txn_begin(s));
	for (i = 0; i < PRIMS; i++)
		TOK(sg_prim_create(s, SG_POINTS, &p[i]));
	TOK(sg_txn_commit(s));
	while (atomic_load(&d->c->drawn) < TARGET && sgt_now() < d->c->end) {
		uint64_t k, lo = UINT64_MAX, hi = 0, id, data;
		int drawn = 0;
		TOK(sg_txn_begin(s));
		for (i = 0; i < PRIMS; i++) {
			pos[0] = (float)i;
			TOK(sg_prim_set_array(s, p[i], SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
		}
		if (sgt_rand_below(&rng, 8) == 0) {
			/* A fresh prim and new texels: keys from creation and from
			 * a texture's data too. */
			i = (int)sgt_rand_below(&rng, PRIMS);
			TOK(sg_prim_destroy(s, p[i]));
			TOK(sg_prim_create(s, SG_LINES, &p[i]));
			TOK(sg_texture_set_image(s, t, 1, 1, &texel, SG_COPY, NULL, NULL));
		}
		TOK(sg_txn_commit(s));
		for (i = 0; i < PRIMS; i++) {
			TOK(sg_prim_get_key(s, p[i], &k));
			push(d, k);
			lo = k < lo ? k : lo;
			hi = k > hi ? k : hi;
			drawn++;
		}
		TOK(sg_texture_get_keys(s, t, &id, &data));
		if (data > last_max) { /* new texels this commit */
			push(d, data);
			lo = data < lo ? data : lo;
			hi = data > hi ? data : hi;
			drawn++;
		}
		if (lo <= last_max)
			d->order_errors++;
		last_max = hi;
		d->commits++;
		atomic_fetch_add(&d->c->drawn, drawn);
	}
	{
		uint64_t id, data;
		TOK(sg_texture_get_keys(s, t, &id, &data));
		push(d, id); /* the identity key: drawn once, at creation */
	}
	for (i = 0; i < PRIMS; i++)
		TOK(sg_prim_destroy(s, p[i]));
	TOK(sg_texture_destroy(s, t));
	return NULL;
}

static int cmp_u64(const void *a, const void *b)
{
	uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
	return x < y ? -1 : x > y;
}

static void test_keys_unique(void **state)
{
	struct keyctx c;
	struct drawer d[THREADS];
	uint64_t *all;
	size_t n = 0, i, dups = 0;
	long commits = 0, order = 0;
	(void)state;
	atomic_store(&sgt_tfails, 0);
	memset(&c, 0, sizeof c);
	memset(d, 0, sizeof d);
	c.scene[0] = sgt_scene_new();
	c.scene[1] = sgt_scene_new();
	c.end = sgt_now() + sgt_seconds(5.0);
	for (i = 0; i < THREADS; i++) {
		d[i].c = &c;
		d[i].s = c.scene[i & 1];
		d[i].id = (int)i;
		assert_int_equal(pthread_create(&d[i].th, NULL, drawer_main, &d[i]), 0);
	}
	for (i = 0; i < THREADS; i++) {
		pthread_join(d[i].th, NULL);
		n += d[i].n;
		commits += d[i].commits;
		order += d[i].order_errors;
	}
	assert_no_thread_failures();
	all = malloc(n * sizeof *all);
	assert_non_null(all);
	for (n = 0, i = 0; i < THREADS; i++) {
		memcpy(all + n, d[i].keys, d[i].n * sizeof *all);
		n += d[i].n;
		free(d[i].keys);
	}
	qsort(all, n, sizeof *all, cmp_u64);
	for (i = 1; i < n; i++)
		if (all[i] == all[i - 1] && dups++ < 5)
			print_error("key %llu drawn twice\n", (unsigned long long)all[i]);
	print_message("%zu keys over %ld commits on 2 scenes%s\n", n, commits,
	              n >= (size_t)TARGET ? "" : " (time was up first)");
	assert_int_equal(dups, 0);
	assert_int_equal(order, 0);
	assert_true(all[0] > 0);
	assert_true(n > 10000);
	free(all);
	sgt_scene_empty_and_free(c.scene[0]);
	sgt_scene_empty_and_free(c.scene[1]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_keys_unique),
	};
	return cmocka_run_group_tests_name("keys", tests, NULL, NULL);
}
