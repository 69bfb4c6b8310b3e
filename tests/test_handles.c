/*
 * test_handles.c — foreign handles: a handle of one scene used on another
 * answers SG_ESTALE, even when the other scene has a live object in the
 * same slot with the same reuse count.
 */
#define SG_GOLDEN_DIR "" /* sgt_render.h wants one; no golden image here */
#include "sgt_render.h"

static void test_foreign_handles(void **st)
{
	sg_scene *a, *b;
	sg_node na, nb;
	sg_prim pa, pb;
	char name[16];
	(void)st;
	OK(sg_scene_create(NULL, &a));
	OK(sg_scene_create(NULL, &b));
	/* The first object of each pool: the same slot, the same reuse count. */
	OK(sg_node_create(a, &na));
	OK(sg_node_create(b, &nb));
	OK(sg_prim_create(a, SG_TRIANGLES, &pa));
	OK(sg_prim_create(b, SG_TRIANGLES, &pb));
	assert_true(na.id != nb.id);
	OK(sg_node_set_name(b, nb, "b's"));
	assert_int_equal(sg_node_set_name(b, na, "a's"), SG_ESTALE);
	assert_int_equal(sg_node_get_name(b, na, name, sizeof name), SG_ESTALE);
	assert_int_equal(sg_node_destroy(b, na), SG_ESTALE);
	assert_int_equal(sg_prim_destroy(b, pa), SG_ESTALE);
	assert_int_equal(sg_node_add_prim(b, nb, pa), SG_ESTALE);
	OK(sg_node_get_name(b, nb, name, sizeof name));
	assert_string_equal(name, "b's"); /* untouched */
	OK(sg_scene_destroy(a));
	OK(sg_scene_destroy(b));
}

int main(void)
{
	const struct CMUnitTest tests[] = {cmocka_unit_test(test_foreign_handles)};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
