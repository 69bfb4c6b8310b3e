/*
 * test_big.c — a scene past 2^22 nodes, the slot space a pool had until
 * it became SG_POOL_SLOT_LIMIT (2^26): nodes in slots above 2^22 are whole
 * nodes (children of a group, translated, read back in a reader section,
 * destroyed and stale after), and a pool capped past 2^22 answers
 * SG_EFULL at its cap and changes nothing.  Plain builds only
 * (tests/CMakeLists.txt): each scene holds about 800 MB, which the
 * sanitizers' shadow memory would make several GB.
 */
#include "sgt.h"
#include "handle.h"

#define OLD_LIMIT (1u << 22)
#define BATCH 65536u

/* n more nodes in transactions of BATCH; *last: the last one. */
static void create_nodes(sg_scene *s, uint32_t n, sg_node *last)
{
	uint32_t i;
	for (i = 0; i < n; i++) {
		if (i % BATCH == 0)
			OK(sg_txn_begin(s));
		OK(sg_node_create(s, last));
		if (i % BATCH == BATCH - 1 || i == n - 1)
			OK(sg_txn_commit(s));
	}
}

static void test_nodes_past_the_old_limit(void **st)
{
	enum { TAIL = 1000 };
	sg_scene *s;
	sg_scene_stats ss;
	sg_node g, last, tail[TAIL], got[TAIL + 1];
	float m[16];
	size_t n;
	uint32_t i;
	(void)st;
	OK(sg_scene_create(NULL, &s));
	OK(sg_node_create(s, &g));
	create_nodes(s, OLD_LIMIT, &last);
	/* Every slot below 2^22 is taken: these are the first above it. */
	OK(sg_txn_begin(s));
	for (i = 0; i < TAIL; i++) {
		float t[3] = {(float)i, -(float)i, 0.5f};
		OK(sg_node_create(s, &tail[i]));
		assert_true(sgi_handle_idx(tail[i].id) >= OLD_LIMIT);
		OK(sg_node_set_translate(s, tail[i], t));
		OK(sg_node_add_child(s, g, tail[i]));
	}
	OK(sg_txn_commit(s));
	OK(sg_scene_stats_get(s, &ss));
	assert_int_equal(ss.nodes, 1 + OLD_LIMIT + TAIL);
	assert_true(ss.node_slots > OLD_LIMIT);

	OK(sg_read_begin(s));
	OK(sg_node_get_children(s, g, got, TAIL + 1, &n));
	assert_int_equal(n, TAIL);
	for (i = 0; i < TAIL; i++) {
		assert_true(got[i].id == tail[i].id);
		OK(sg_node_get_local_matrix(s, tail[i], m));
		assert_true(m[12] == (float)i && m[13] == -(float)i && m[14] == 0.5f);
	}
	OK(sg_read_end(s));

	OK(sg_node_destroy(s, tail[TAIL - 1]));
	EXPECT(SG_ESTALE, sg_node_set_translate(s, tail[TAIL - 1], m));
	OK(sg_read_begin(s));
	OK(sg_node_get_children(s, g, got, TAIL + 1, &n));
	assert_int_equal(n, TAIL - 1);
	OK(sg_read_end(s));
	OK(sg_scene_destroy(s));
}

/* The cap holds past 2^22 as below it: the create past it fails with a
 * message, the transaction's other work commits, and nothing is added. */
static void test_cap_past_the_old_limit(void **st)
{
	sg_scene_config c;
	sg_scene *s;
	sg_scene_stats ss;
	sg_node last, extra = {0};
	(void)st;
	sg_scene_config_default(&c);
	assert_true(c.nodes.max == SG_POOL_SLOT_LIMIT);
	c.nodes.max = OLD_LIMIT + 8;
	OK(sg_scene_create(&c, &s));
	create_nodes(s, OLD_LIMIT + 8, &last);
	OK(sg_txn_begin(s));
	EXPECT(SG_EFULL, sg_node_create(s, &extra));
	assert_non_null(strstr(sg_errmsg(), "full"));
	assert_true(extra.id == 0);
	OK(sg_node_set_translate(s, last, (const float[3]){1, 2, 3}));
	OK(sg_txn_commit(s));
	OK(sg_scene_stats_get(s, &ss));
	assert_int_equal(ss.nodes, OLD_LIMIT + 8);
	OK(sg_scene_destroy(s));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nodes_past_the_old_limit),
		cmocka_unit_test(test_cap_past_the_old_limit),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
