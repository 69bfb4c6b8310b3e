/*
 * test_ids.c — id lists of one entry held inline (lib/src/ids.c, "One
 * entry inline"): every list function reads them as it reads a node of
 * one, a list grows out of them into a node and shrinks back to nothing,
 * and what does not fit (a key past 2^31, a boxed list) gets a node.  Then
 * a scene whose relation keys cross 2^31 mid-build: links, counts, edits
 * and removals agree on both sides of the line.
 */
#include "sgt.h"
#include "internal.h"

#define BIG ((uint64_t)1 << 31)

/* Every entry of t through the iterator, which hands out real leaves. */
static uint32_t walk(const struct sgi_ids *t, uint32_t *id, uint64_t *key, uint32_t cap)
{
	struct sgi_ids_it it;
	const struct sgi_ids *l;
	uint32_t n = 0, i;
	sgi_ids_it_init(&it, t);
	while ((l = sgi_ids_it_next(&it))) {
		assert_false(sgi_ids_inline(l));
		for (i = 0; i < l->n && n < cap; i++, n++) {
			id[n] = sgi_ids_leaf(l)[i];
			key[n] = sgi_ids_leaf_keys(l)[i];
		}
	}
	return n;
}

static int rm_cb(void *arg, uint64_t key)
{
	uint64_t *log = arg;
	log[log[0]++ + 1] = key;
	return 0;
}

static int add_cb(void *arg, uint32_t id, uint64_t key)
{
	uint64_t *log = arg;
	log[log[0]++ + 1] = (uint64_t)id << 40 | key;
	return 0;
}

static void test_one_entry(void **state)
{
	struct sgi_ids *t = NULL, *u = NULL, *v;
	uint32_t id[4], got;
	uint64_t key[4], k;
	(void)state;
	assert_int_equal(sgi_ids_append(NULL, 7, 42, 0, &t), 0);
	assert_true(sgi_ids_inline(t));
	assert_int_equal(sgi_ids_count(t), 1);
	assert_int_equal(sgi_ids_at(t, 0), 7);
	assert_int_equal(sgi_ids_at(t, 1), SGI_NIL);
	assert_int_equal(sgi_ids_last_key(t), 42);
	assert_int_equal(sgi_ids_find(t, 7, &k), 1);
	assert_int_equal(k, 42);
	assert_int_equal(sgi_ids_find(t, 8, &k), 0);
	assert_int_equal(sgi_ids_find_key(t, 42, &got), 1);
	assert_int_equal(got, 7);
	assert_int_equal(sgi_ids_find_key(t, 41, &got), 0);
	assert_int_equal(walk(t, id, key, 4), 1);
	assert_int_equal(id[0], 7);
	assert_int_equal(key[0], 42);
	assert_null(sgi_ids_box(t));
	/* References are nothing to take or drop. */
	assert_ptr_equal(sgi_ids_ref(t), t);
	sgi_ids_unref(t);
	sgi_ids_unref(t);
	sgi_ids_fix(t, NULL, NULL);
	/* Marking: no box, so nothing changes; an absent key says so. */
	v = t;
	assert_int_equal(sgi_ids_mark(&v, 42), 0);
	assert_ptr_equal(v, t);
	assert_int_equal(sgi_ids_mark(&v, 43), 1);
	assert_ptr_equal(v, t);
	/* Growing: a node of two, the source unchanged. */
	assert_int_equal(sgi_ids_append(t, 9, 50, 0, &u), 0);
	assert_false(sgi_ids_inline(u));
	assert_int_equal(sgi_ids_count(u), 2);
	assert_int_equal(walk(u, id, key, 4), 2);
	assert_true(id[0] == 7 && key[0] == 42 && id[1] == 9 && key[1] == 50);
	assert_int_equal(sgi_ids_at(t, 0), 7);
	assert_int_equal(sgi_ids_count(t), 1);
	sgi_ids_unref(u);
	/* Removing: the wrong key is refused, the right one empties it. */
	u = t;
	assert_int_equal(sgi_ids_remove(t, 41, &u), 1);
	assert_ptr_equal(u, t);
	assert_int_equal(sgi_ids_remove(t, 42, &u), 0);
	assert_null(u);
	/* Pushing: onto nothing, inline; onto one, a node. */
	v = NULL;
	assert_int_equal(sgi_ids_push(&v, 3, 5, 0), 0);
	assert_true(sgi_ids_inline(v));
	assert_int_equal(sgi_ids_push(&v, 4, 6, 0), 0);
	assert_false(sgi_ids_inline(v));
	assert_int_equal(walk(v, id, key, 4), 2);
	assert_true(id[0] == 3 && key[0] == 5 && id[1] == 4 && key[1] == 6);
	/* And back to one by removal: a node of one, read the same. */
	assert_int_equal(sgi_ids_remove(v, 5, &u), 0);
	assert_int_equal(sgi_ids_count(u), 1);
	assert_int_equal(sgi_ids_at(u, 0), 4);
	sgi_ids_unref(u);
	sgi_ids_unref(v);
}

static void test_what_does_not_fit(void **state)
{
	struct sgi_ids *t = NULL;
	uint32_t got;
	(void)state;
	/* The largest key that fits, the smallest that does not, the
	 * largest id. */
	assert_int_equal(sgi_ids_append(NULL, UINT32_MAX - 1, BIG - 1, 0, &t), 0);
	assert_true(sgi_ids_inline(t));
	assert_int_equal(sgi_ids_at(t, 0), UINT32_MAX - 1);
	assert_int_equal(sgi_ids_last_key(t), BIG - 1);
	assert_int_equal(sgi_ids_append(NULL, 5, BIG, 0, &t), 0);
	assert_false(sgi_ids_inline(t));
	assert_int_equal(sgi_ids_last_key(t), BIG);
	assert_int_equal(sgi_ids_find_key(t, BIG, &got), 1);
	assert_int_equal(got, 5);
	sgi_ids_unref(t);
	/* A boxed list (children) is always a node: it keeps a box. */
	assert_int_equal(sgi_ids_append(NULL, 5, 1, 1, &t), 0);
	assert_false(sgi_ids_inline(t));
	assert_non_null(sgi_ids_box(t));
	sgi_ids_unref(t);
}

static void test_diff(void **state)
{
	struct sgi_ids *a = NULL, *b = NULL, *c = NULL;
	uint64_t log[8] = {0};
	(void)state;
	assert_int_equal(sgi_ids_append(NULL, 1, 10, 0, &a), 0);
	assert_int_equal(sgi_ids_append(NULL, 2, 20, 0, &b), 0);
	assert_int_equal(sgi_ids_append(a, 3, 30, 0, &c), 0);
	assert_int_equal(sgi_ids_diff(a, a, rm_cb, add_cb, log), 0);
	assert_int_equal(log[0], 0);
	assert_int_equal(sgi_ids_diff(a, b, rm_cb, add_cb, log), 0);
	assert_int_equal(log[0], 2);
	assert_int_equal(log[1], 10);
	assert_int_equal(log[2], (uint64_t)2 << 40 | 20);
	log[0] = 0;
	assert_int_equal(sgi_ids_diff(a, c, rm_cb, add_cb, log), 0);
	assert_int_equal(log[0], 1);
	assert_int_equal(log[1], (uint64_t)3 << 40 | 30);
	log[0] = 0;
	assert_int_equal(sgi_ids_diff(c, a, rm_cb, add_cb, log), 0);
	assert_int_equal(log[0], 1);
	assert_int_equal(log[1], 30);
	sgi_ids_unref(c);
}

/* kid has one parent, p, and one primitive, q. */
static void one_link(sg_scene *s, sg_node kid, sg_node p, sg_prim q)
{
	sg_node par[2];
	sg_prim pri[2];
	size_t c;
	OK(sg_node_get_parents(s, kid, par, 2, &c));
	assert_int_equal(c, 1);
	assert_true(sgt_same(par[0], p));
	OK(sg_node_get_prims(s, kid, pri, 2, &c));
	assert_int_equal(c, 1);
	assert_int_equal(pri[0].id, q.id);
}

/* A scene's relations on both sides of the key that no longer fits:
 * children, parents, primitives and owners agree in every getter. */
static void test_keys_cross_the_line(void **state)
{
	sg_scene *s = *state;
	enum { N = 12 };
	sg_node g, kid[N], out[N + 1];
	sg_prim q, pout[2];
	size_t c;
	int i;
	OK(sg_node_create(s, &g));
	OK(sg_prim_create(s, SG_POINTS, &q));
	s->keys = BIG - N / 2 - 1; /* writers only; no transaction is open */
	for (i = 0; i < N; i++) {
		OK(sg_node_create(s, &kid[i]));
		OK(sg_node_add_child(s, g, kid[i]));
		OK(sg_node_add_prim(s, kid[i], q));
	}
	assert_true(s->keys > BIG);
	OK(sg_node_get_children(s, g, out, N + 1, &c));
	assert_int_equal(c, N);
	for (i = 0; i < N; i++) {
		assert_true(sgt_same(out[i], kid[i]));
		one_link(s, kid[i], g, q);
	}
	/* A second parent and a second primitive on one inline and one node
	 * list each, then both removed again. */
	for (i = N / 2 - 1; i <= N / 2; i++) {
		sg_node h;
		sg_prim r;
		OK(sg_node_create(s, &h));
		OK(sg_prim_create(s, SG_POINTS, &r));
		OK(sg_node_add_child(s, h, kid[i]));
		OK(sg_node_add_prim(s, kid[i], r));
		OK(sg_node_get_parents(s, kid[i], out, 3, &c));
		assert_int_equal(c, 2);
		assert_true(sgt_same(out[0], g) && sgt_same(out[1], h));
		OK(sg_node_get_prims(s, kid[i], pout, 2, &c));
		assert_int_equal(c, 2);
		OK(sg_node_remove_child(s, g, kid[i]));
		OK(sg_node_remove_prim(s, kid[i], q));
		one_link(s, kid[i], h, r);
		OK(sg_node_remove_child(s, h, kid[i]));
		OK(sg_node_get_parents(s, kid[i], out, 3, &c));
		assert_int_equal(c, 0);
		OK(sg_node_destroy(s, h));
		OK(sg_node_remove_prim(s, kid[i], r));
		OK(sg_prim_destroy(s, r));
	}
	OK(sg_node_get_children(s, g, out, N + 1, &c));
	assert_int_equal(c, N - 2);
	/* Removing by a key that does not fit, and by one that does. */
	OK(sg_node_remove_child(s, g, kid[N - 1]));
	OK(sg_node_remove_child(s, g, kid[0]));
	OK(sg_node_get_children(s, g, out, N + 1, &c));
	assert_int_equal(c, N - 4);
	EXPECT(SG_ENOENT, sg_node_remove_child(s, g, kid[0]));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_one_entry),
		cmocka_unit_test(test_what_does_not_fit),
		cmocka_unit_test(test_diff),
		cmocka_unit_test_setup_teardown(test_keys_cross_the_line, sgt_setup_scene, sgt_teardown_scene),
	};
	return cmocka_run_group_tests_name("ids", tests, NULL, NULL);
}
