/*
 * test_texture.c — sg/texture.h: creation, images, parameters, the two
 * context cache keys (identity: new per texture; data: new per change),
 * borrowed texels.
 */
#include "sgt.h"

static void keys(sg_scene *s, sg_texture t, uint64_t *id, uint64_t *data)
{
	OK(sg_texture_get_keys(s, t, id, data));
}

static void test_create(void **state)
{
	sg_scene *s = *state;
	sg_texture t = {0x66};
	uint32_t px[4] = {1, 2, 3, 4};
	int w = 0, h = 0;
	sg_texture_params p;
	uint64_t k = 0;
	OK(sg_texture_create(s, 2, 2, px, SG_COPY, NULL, NULL, &t));
	px[0] = 9; /* copied */
	OK(sg_texture_get_size(s, t, &w, &h));
	assert_true(w == 2 && h == 2);
	OK(sg_texture_get_params(s, t, &p));
	assert_int_equal(p.min_filter, SG_FILTER_LINEAR);
	assert_int_equal(p.mag_filter, SG_FILTER_LINEAR);
	assert_int_equal(p.wrap_s, SG_WRAP_REPEAT);
	assert_int_equal(p.wrap_t, SG_WRAP_REPEAT);
	assert_int_equal(p.mipmap, 0);
	EXPECT(SG_EINVAL, sg_texture_get_size(s, t, NULL, &h));
	EXPECT(SG_EINVAL, sg_texture_get_size(s, t, &w, NULL));
	EXPECT(SG_EINVAL, sg_texture_get_params(s, t, NULL));
	EXPECT(SG_EINVAL, sg_texture_get_keys(s, t, NULL, &k));
	EXPECT(SG_ESTALE, sg_texture_get_size(s, SG_NULL_TEXTURE, &w, &h));
	EXPECT(SG_ESTALE, sg_texture_get_params(s, SG_NULL_TEXTURE, &p));
	EXPECT(SG_EINVAL, sg_texture_get_size(NULL, t, &w, &h));
	OK(sg_texture_destroy(s, t));
	EXPECT(SG_ESTALE, sg_texture_get_size(s, t, &w, &h));
	EXPECT(SG_ESTALE, sg_texture_destroy(s, t));
	EXPECT(SG_ESTALE, sg_texture_destroy(s, SG_NULL_TEXTURE));
	EXPECT(SG_EINVAL, sg_texture_destroy(NULL, t));
}

static void test_create_refused(void **state)
{
	sg_scene *s = *state;
	sg_texture t = {0x66};
	uint32_t px[4] = {0};
	sg_scene_stats a, b;
	struct sgt_freecount fc;
	int i;
	static const int dims[][2] = {{0, 1}, {1, 0}, {-1, 1}, {1, -5}, {16385, 1}, {1, 16385}};
	OK(sg_scene_stats_get(s, &a));
	for (i = 0; i < 6; i++) {
		EXPECT(SG_EINVAL, sg_texture_create(s, dims[i][0], dims[i][1], px, SG_COPY, NULL, NULL, &t));
		fc = (struct sgt_freecount){.expect = px};
		EXPECT(SG_EINVAL, sg_texture_create(s, dims[i][0], dims[i][1], px, SG_BORROW, sgt_count_free, &fc, &t));
		assert_int_equal(fc.calls, 1);
		assert_int_equal(fc.wrong, 0);
	}
	EXPECT(SG_EINVAL, sg_texture_create(s, 1, 1, NULL, SG_COPY, NULL, NULL, &t));
	EXPECT(SG_EINVAL, sg_texture_create(s, 1, 1, px, (sg_data_mode)3, NULL, NULL, &t));
	fc = (struct sgt_freecount){0};
	EXPECT(SG_EINVAL, sg_texture_create(s, 1, 1, px, SG_BORROW, sgt_count_free, &fc, NULL));
	assert_int_equal(fc.calls, 1);
	fc = (struct sgt_freecount){0};
	EXPECT(SG_EINVAL, sg_texture_create(NULL, 1, 1, px, SG_BORROW, sgt_count_free, &fc, &t));
	assert_int_equal(fc.calls, 1);
	fc = (struct sgt_freecount){0};
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_texture_create(s, 1, 1, px, SG_BORROW, sgt_count_free, &fc, &t));
	OK(sg_read_end(s));
	assert_int_equal(fc.calls, 1);
	assert_int_equal(t.id, 0x66);
	OK(sg_scene_stats_get(s, &b));
	assert_int_equal(b.textures, a.textures);
	assert_int_equal(b.commits, a.commits);
}

static void test_keys(void **state)
{
	sg_scene *s = *state;
	sg_texture t, u;
	uint32_t px[4] = {0}, big[16] = {0};
	uint64_t id0, d0, id1, d1, id2, d2, idu, du;
	sg_texture_params p = {SG_FILTER_NEAREST, SG_FILTER_NEAREST, SG_WRAP_CLAMP, SG_WRAP_CLAMP, 1}, out;
	int w, h;
	OK(sg_texture_create(s, 2, 2, px, SG_COPY, NULL, NULL, &t));
	keys(s, t, &id0, &d0);
	assert_true(id0 != 0 && d0 != 0 && id0 != d0);
	/* New texels: new data key, same identity. */
	OK(sg_texture_set_image(s, t, 4, 4, big, SG_COPY, NULL, NULL));
	keys(s, t, &id1, &d1);
	assert_int_equal(id1, id0);
	assert_true(d1 > d0);
	OK(sg_texture_get_size(s, t, &w, &h));
	assert_true(w == 4 && h == 4);
	/* New parameters: the same. */
	OK(sg_texture_set_params(s, t, &p));
	keys(s, t, &id2, &d2);
	assert_int_equal(id2, id0);
	assert_true(d2 > d1);
	OK(sg_texture_get_params(s, t, &out));
	assert_memory_equal(&out, &p, sizeof p);
	/* Another texture: another identity. */
	OK(sg_texture_create(s, 1, 1, px, SG_COPY, NULL, NULL, &u));
	keys(s, u, &idu, &du);
	assert_true(idu != id0 && idu > d2 && du != d2);
	/* Refused changes keep both keys and the state. */
	EXPECT(SG_EINVAL, sg_texture_set_image(s, t, 0, 4, big, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_texture_set_image(s, t, 4, 4, NULL, SG_COPY, NULL, NULL));
	EXPECT(SG_ESTALE, sg_texture_set_image(s, SG_NULL_TEXTURE, 4, 4, big, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_texture_set_image(NULL, t, 4, 4, big, SG_COPY, NULL, NULL));
	{
		int i;
		for (i = 0; i < 5; i++) {
			sg_texture_params b = p;
			switch (i) {
			case 0: b.min_filter = (sg_filter)2; break;
			case 1: b.mag_filter = (sg_filter)-1; break;
			case 2: b.wrap_s = (sg_wrap)2; break;
			case 3: b.wrap_t = (sg_wrap)9; break;
			case 4: b.mipmap = 2; break;
			}
			EXPECT(SG_EINVAL, sg_texture_set_params(s, t, &b));
		}
	}
	EXPECT(SG_EINVAL, sg_texture_set_params(s, t, NULL));
	EXPECT(SG_ESTALE, sg_texture_set_params(s, SG_NULL_TEXTURE, &p));
	EXPECT(SG_EINVAL, sg_texture_set_params(NULL, t, &p));
	keys(s, t, &id1, &d1);
	assert_int_equal(id1, id0);
	assert_int_equal(d1, d2);
	OK(sg_texture_get_params(s, t, &out));
	assert_memory_equal(&out, &p, sizeof p);
	OK(sg_texture_get_size(s, t, &w, &h));
	assert_true(w == 4 && h == 4);
	EXPECT(SG_EINVAL, sg_texture_get_keys(s, t, &id1, NULL));
	EXPECT(SG_EINVAL, sg_texture_get_keys(s, t, NULL, &d1));
	EXPECT(SG_ESTALE, sg_texture_get_keys(s, SG_NULL_TEXTURE, &id1, &d1));
	EXPECT(SG_EINVAL, sg_texture_get_keys(NULL, t, &id1, &d1));
	/* Destroyed, then a new texture in the same slot: a new identity. */
	OK(sg_texture_destroy(s, t));
	OK(sg_scene_quiesce(s));
	{
		sg_texture v;
		uint64_t idv, dv;
		OK(sg_texture_create(s, 1, 1, px, SG_COPY, NULL, NULL, &v));
		assert_int_equal((uint32_t)v.id, (uint32_t)t.id);
		keys(s, v, &idv, &dv);
		assert_true(idv != id0 && idv > idu);
		EXPECT(SG_ESTALE, sg_texture_get_keys(s, t, &id1, &d1));
		OK(sg_texture_destroy(s, v));
	}
	OK(sg_texture_destroy(s, u));
}

static void test_borrow(void **state)
{
	sg_scene *s = *state;
	sg_texture t;
	uint32_t *a = calloc(4, 4), *b = calloc(16, 4);
	struct sgt_freecount fa = {.expect = a}, fb = {.expect = b}, fc;
	OK(sg_texture_create(s, 2, 2, a, SG_BORROW, sgt_count_free, &fa, &t));
	OK(sg_texture_set_params(s, t, &(sg_texture_params){0}));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fa.calls, 0); /* still the current texels */
	OK(sg_texture_set_image(s, t, 4, 4, b, SG_BORROW, sgt_count_free, &fb));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fa.calls, 1);
	assert_int_equal(fa.wrong, 0);
	/* Failed set_image frees its borrowed texels at once. */
	fc = (struct sgt_freecount){.expect = a};
	EXPECT(SG_EINVAL, sg_texture_set_image(s, t, 0, 0, a, SG_BORROW, sgt_count_free, &fc));
	assert_int_equal(fc.calls, 1);
	fc = (struct sgt_freecount){.expect = a};
	EXPECT(SG_ESTALE, sg_texture_set_image(s, SG_NULL_TEXTURE, 2, 2, a, SG_BORROW, sgt_count_free, &fc));
	assert_int_equal(fc.calls, 1);
	fc = (struct sgt_freecount){.expect = a};
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_texture_set_image(s, t, 2, 2, a, SG_BORROW, sgt_count_free, &fc));
	OK(sg_read_end(s));
	assert_int_equal(fc.calls, 1);
	/* Destroyed: freed once reclaimed. */
	OK(sg_texture_destroy(s, t));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fb.calls, 1);
	assert_int_equal(fb.wrong, 0);
	free(a);
	free(b);
}

static void test_texture_in_reader_section(void **state)
{
	sg_scene *s = *state;
	sg_texture t;
	uint32_t px = 0;
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t));
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_texture_set_image(s, t, 1, 1, &px, SG_COPY, NULL, NULL));
	EXPECT(SG_ESTATE, sg_texture_set_params(s, t, &(sg_texture_params){0}));
	EXPECT(SG_ESTATE, sg_texture_destroy(s, t));
	OK(sg_read_end(s));
	OK(sg_texture_destroy(s, t));
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, sgt_setup_scene, sgt_teardown_scene)
	const struct CMUnitTest tests[] = {
		T(test_create), T(test_create_refused), T(test_keys), T(test_borrow), T(test_texture_in_reader_section),
	};
	return cmocka_run_group_tests_name("texture", tests, NULL, NULL);
}
