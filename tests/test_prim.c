/*
 * test_prim.c — sg/prim.h: creation, arrays (copied and borrowed), edits,
 * reads, textures, context cache keys, bounds.  Borrowed data's free
 * function is called exactly once: when the last version using it is
 * reclaimed (after replacement or destruction, seen after quiesce), or at
 * once when the call that would have taken it fails.
 */
#include <sys/mman.h>
#include <unistd.h>

#include "sgt.h"

static uint64_t key(sg_scene *s, sg_prim p)
{
	uint64_t k = 0;
	OK(sg_prim_get_key(s, p, &k));
	return k;
}

static void test_create(void **state)
{
	sg_scene *s = *state;
	sg_prim p = {0x55}, q;
	sg_prim_type t;
	int i;
	EXPECT(SG_EINVAL, sg_prim_create(s, SG_PRIM_TYPE_COUNT, &p));
	EXPECT(SG_EINVAL, sg_prim_create(s, (sg_prim_type)-1, &p));
	EXPECT(SG_EINVAL, sg_prim_create(s, SG_POINTS, NULL));
	EXPECT(SG_EINVAL, sg_prim_create(NULL, SG_POINTS, &p));
	assert_int_equal(p.id, 0x55);
	for (i = 0; i < SG_PRIM_TYPE_COUNT; i++) {
		uint32_t c = 7;
		OK(sg_prim_create(s, (sg_prim_type)i, &q));
		OK(sg_prim_get_type(s, q, &t));
		assert_int_equal(t, i);
		OK(sg_prim_get_count(s, q, SG_ATTR_POSITION, &c));
		assert_int_equal(c, 0);
		OK(sg_prim_destroy(s, q));
		EXPECT(SG_ESTALE, sg_prim_get_type(s, q, &t));
		EXPECT(SG_ESTALE, sg_prim_destroy(s, q));
	}
	EXPECT(SG_EINVAL, sg_prim_get_type(s, q, NULL));
	EXPECT(SG_ESTALE, sg_prim_get_type(s, SG_NULL_PRIM, &t));
	EXPECT(SG_ESTALE, sg_prim_destroy(s, SG_NULL_PRIM));
	EXPECT(SG_EINVAL, sg_prim_destroy(NULL, q));
	EXPECT(SG_EINVAL, sg_prim_get_type(NULL, q, &t));
}

static void test_arrays_copy(void **state)
{
	sg_scene *s = *state;
	sg_prim p;
	float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, out[9], nrm[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
	float col[8] = {1, 0, 0, 1, 0, 1, 0, 1}, tc[4] = {0, 0, 1, 1};
	uint32_t idx[3] = {0, 1, 2}, iout[3], c;
	OK(sg_prim_create(s, SG_INDEXED_TRIANGLES, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 3, SG_COPY, NULL, NULL));
	pos[0] = 42; /* copied: our later change is not seen */
	OK(sg_prim_read_array(s, p, SG_ATTR_POSITION, 0, out, 3));
	assert_true(out[0] == 0 && out[3] == 1 && out[7] == 1);
	pos[0] = 0;
	/* Arrays may be set in any order and with any counts (the renderer
	 * reports mismatches). */
	OK(sg_prim_set_array(s, p, SG_ATTR_NORMAL, nrm, 3, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, p, SG_ATTR_COLOR, col, 2, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, p, SG_ATTR_TEXCOORD, tc, 2, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, p, SG_ATTR_INDEX, idx, 3, SG_COPY, NULL, NULL));
	OK(sg_prim_get_count(s, p, SG_ATTR_COLOR, &c));
	assert_int_equal(c, 2);
	OK(sg_prim_read_array(s, p, SG_ATTR_INDEX, 1, iout, 2));
	assert_true(iout[0] == 1 && iout[1] == 2);
	/* Indices are not floats: any value is fine (range is the renderer's). */
	idx[2] = 0xffffffffu;
	OK(sg_prim_set_array(s, p, SG_ATTR_INDEX, idx, 3, SG_COPY, NULL, NULL));
	/* Reads: ranges, NULL, empty reads, absent arrays. */
	EXPECT(SG_EINVAL, sg_prim_read_array(s, p, SG_ATTR_POSITION, 0, out, 4));
	EXPECT(SG_EINVAL, sg_prim_read_array(s, p, SG_ATTR_POSITION, 4, out, 0));
	EXPECT(SG_EINVAL, sg_prim_read_array(s, p, SG_ATTR_POSITION, 3, out, 1));
	EXPECT(SG_EINVAL, sg_prim_read_array(s, p, SG_ATTR_POSITION, 1, NULL, 1));
	EXPECT(SG_EINVAL, sg_prim_read_array(s, p, SG_ATTR_COUNT, 0, out, 1));
	EXPECT(SG_EINVAL, sg_prim_read_array(s, p, (sg_attrib)-1, 0, out, 1));
	OK(sg_prim_read_array(s, p, SG_ATTR_POSITION, 3, NULL, 0));
	OK(sg_prim_read_array(s, p, SG_ATTR_POSITION, 1, out, 2));
	assert_true(out[0] == 1 && out[4] == 1);
	EXPECT(SG_ESTALE, sg_prim_read_array(s, SG_NULL_PRIM, SG_ATTR_POSITION, 0, out, 1));
	EXPECT(SG_EINVAL, sg_prim_read_array(NULL, p, SG_ATTR_POSITION, 0, out, 1));
	EXPECT(SG_EINVAL, sg_prim_get_count(s, p, SG_ATTR_COUNT, &c));
	EXPECT(SG_EINVAL, sg_prim_get_count(s, p, SG_ATTR_POSITION, NULL));
	EXPECT(SG_ESTALE, sg_prim_get_count(s, SG_NULL_PRIM, SG_ATTR_POSITION, &c));
	EXPECT(SG_EINVAL, sg_prim_get_count(NULL, p, SG_ATTR_POSITION, &c));
	/* Removing an array: count 0, data NULL. */
	OK(sg_prim_set_array(s, p, SG_ATTR_COLOR, NULL, 0, SG_COPY, NULL, NULL));
	OK(sg_prim_get_count(s, p, SG_ATTR_COLOR, &c));
	assert_int_equal(c, 0);
	OK(sg_prim_read_array(s, p, SG_ATTR_COLOR, 0, NULL, 0));
	/* An absent array: the same answer from reading as from editing. */
	EXPECT(SG_ENOENT, sg_prim_read_array(s, p, SG_ATTR_COLOR, 0, out, 1));
	EXPECT(SG_ENOENT, sg_prim_edit_array(s, p, SG_ATTR_COLOR, 0, out, 1));
	OK(sg_prim_set_array(s, p, SG_ATTR_COLOR, NULL, 0, SG_BORROW, NULL, NULL)); /* absent: still fine */
	OK(sg_prim_destroy(s, p));
}

static void test_arrays_refused(void **state)
{
	sg_scene *s = *state;
	sg_prim p;
	float pos[6] = {0, 0, 0, 1, 1, 1}, bad[6] = {0, 0, 0, 1, NAN, 1}, inf[4] = {0, 0, 0, INFINITY};
	struct sgt_buf d0 = {0}, d1 = {0};
	uint64_t k;
	OK(sg_prim_create(s, SG_LINES, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, SG_COPY, NULL, NULL));
	k = key(s, p);
	sgt_digest(s, NULL, 0, &p, 1, NULL, 0, &d0);
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_COUNT, pos, 2, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, (sg_attrib)-1, pos, 2, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, (sg_data_mode)2, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, NULL, 2, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 0, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, UINT32_MAX, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, bad, 2, SG_COPY, NULL, NULL));
	assert_non_null(strstr(sg_errmsg(), "finite"));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_NORMAL, bad, 2, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_COLOR, inf, 1, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_TEXCOORD, bad + 3, 1, SG_COPY, NULL, NULL));
	EXPECT(SG_ESTALE, sg_prim_set_array(s, SG_NULL_PRIM, SG_ATTR_POSITION, pos, 2, SG_COPY, NULL, NULL));
	EXPECT(SG_EINVAL, sg_prim_set_array(NULL, p, SG_ATTR_POSITION, pos, 2, SG_COPY, NULL, NULL));
	/* Edits. */
	EXPECT(SG_ENOENT, sg_prim_edit_array(s, p, SG_ATTR_NORMAL, 0, pos, 1));
	EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 2, pos, 1));
	EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 1, pos, 2));
	EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, UINT32_MAX, pos, 2));
	EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, NULL, 1));
	EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, pos, 0));
	EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, bad + 3, 1));
	EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_COUNT, 0, pos, 1));
	EXPECT(SG_ESTALE, sg_prim_edit_array(s, SG_NULL_PRIM, SG_ATTR_POSITION, 0, pos, 1));
	EXPECT(SG_EINVAL, sg_prim_edit_array(NULL, p, SG_ATTR_POSITION, 0, pos, 1));
	/* An out-of-range edit does not read the caller's buffer: one vertex
	 * just before a page the process may not read, and a count of 1000.
	 * Reading it first (the finiteness scan) faulted here. */
	{
		long pg = sysconf(_SC_PAGESIZE);
		char *m = mmap(NULL, (size_t)(2 * pg), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
		float *one;
		assert_true(m != MAP_FAILED);
		assert_int_equal(mprotect(m + pg, (size_t)pg, PROT_NONE), 0);
		one = (float *)(m + pg) - 3;
		one[0] = one[1] = one[2] = 0.5f;
		EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, one, 1000));
		EXPECT(SG_EINVAL, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 2, one, 1000));
		EXPECT(SG_ENOENT, sg_prim_edit_array(s, p, SG_ATTR_NORMAL, 0, one, 1000));
		munmap(m, (size_t)(2 * pg));
	}
	sgt_digest(s, NULL, 0, &p, 1, NULL, 0, &d1);
	assert_true(sgt_buf_eq(&d0, &d1));
	assert_int_equal(key(s, p), k);
	free(d0.p);
	free(d1.p);
	OK(sg_prim_destroy(s, p));
}

static void test_edit_array(void **state)
{
	sg_scene *s = *state;
	sg_prim p;
	float pos[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2}, e[6] = {5, 5, 5, 6, 6, 6}, out[9], mn[3], mx[3];
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 3, SG_COPY, NULL, NULL));
	OK(sg_prim_edit_array(s, p, SG_ATTR_POSITION, 1, e, 2));
	OK(sg_prim_read_array(s, p, SG_ATTR_POSITION, 0, out, 3));
	assert_true(out[0] == 0 && out[3] == 5 && out[6] == 6);
	OK(sg_prim_get_bounds(s, p, mn, mx));
	assert_true(mn[0] == 0 && mx[0] == 6);
	OK(sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, e + 3, 1)); /* first element, last */
	OK(sg_prim_edit_array(s, p, SG_ATTR_POSITION, 2, e, 1));
	OK(sg_prim_read_array(s, p, SG_ATTR_POSITION, 0, out, 3));
	assert_true(out[0] == 6 && out[3] == 5 && out[6] == 5);
	OK(sg_prim_get_bounds(s, p, mn, mx));
	assert_true(mn[0] == 5 && mx[0] == 6);
	/* Indices edit too. */
	{
		uint32_t idx[4] = {0, 1, 2, 0}, ni = 9, io[4];
		OK(sg_prim_set_array(s, p, SG_ATTR_INDEX, idx, 4, SG_COPY, NULL, NULL));
		OK(sg_prim_edit_array(s, p, SG_ATTR_INDEX, 3, &ni, 1));
		OK(sg_prim_read_array(s, p, SG_ATTR_INDEX, 0, io, 4));
		assert_true(io[3] == 9 && io[2] == 2);
	}
	OK(sg_prim_destroy(s, p));
}

/* Keys: new on every data change, increasing, unique across prims;
 * unchanged by refused calls; one new key per transaction. */
static void test_keys(void **state)
{
	sg_scene *s = *state;
	sg_prim p, q;
	sg_texture t;
	uint32_t px = 0;
	float pos[3] = {1, 2, 3};
	uint64_t k0, k1, k2, k3, k4, k5, k6, kq;
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_prim_create(s, SG_POINTS, &q));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t));
	k0 = key(s, p);
	kq = key(s, q);
	assert_true(k0 != 0 && kq != 0 && k0 != kq);
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	k1 = key(s, p);
	assert_true(k1 > k0 && k1 > kq);
	OK(sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, pos, 1)); /* same values: still a change */
	k2 = key(s, p);
	assert_true(k2 > k1);
	OK(sg_prim_set_texture(s, p, t));
	k3 = key(s, p);
	assert_true(k3 > k2);
	OK(sg_prim_set_texture(s, p, SG_NULL_TEXTURE));
	k4 = key(s, p);
	assert_true(k4 > k3);
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, NULL, 0, SG_COPY, NULL, NULL));
	k5 = key(s, p);
	assert_true(k5 > k4);
	assert_int_equal(key(s, q), kq); /* others untouched */
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 0, SG_COPY, NULL, NULL));
	EXPECT(SG_ENOENT, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, pos, 1));
	EXPECT(SG_ESTALE, sg_prim_set_texture(s, p, (sg_texture){0x1234}));
	assert_int_equal(key(s, p), k5);
	/* Several changes in one transaction: one new key, at commit; inside,
	 * the transaction still reads the old one. */
	OK(sg_txn_begin(s));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, p, SG_ATTR_NORMAL, pos, 1, SG_COPY, NULL, NULL));
	OK(sg_prim_set_array(s, q, SG_ATTR_NORMAL, pos, 1, SG_COPY, NULL, NULL));
	OK(sg_txn_commit(s));
	k6 = key(s, p);
	assert_true(k6 > k5);
	assert_true(key(s, q) > kq && key(s, q) != k6);
	/* An aborted change draws no visible key. */
	OK(sg_txn_begin(s));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, NULL, 0, SG_COPY, NULL, NULL));
	OK(sg_txn_abort(s));
	assert_int_equal(key(s, p), k6);
	EXPECT(SG_EINVAL, sg_prim_get_key(s, p, NULL));
	EXPECT(SG_ESTALE, sg_prim_get_key(s, SG_NULL_PRIM, &k0));
	EXPECT(SG_EINVAL, sg_prim_get_key(NULL, p, &k0));
	OK(sg_prim_destroy(s, p));
	OK(sg_prim_destroy(s, q));
	OK(sg_texture_destroy(s, t));
}

static void test_set_texture(void **state)
{
	sg_scene *s = *state;
	sg_prim p;
	sg_texture t;
	uint32_t px = 0;
	OK(sg_prim_create(s, SG_TRIANGLES, &p));
	OK(sg_texture_create(s, 1, 1, &px, SG_COPY, NULL, NULL, &t));
	OK(sg_prim_set_texture(s, p, t));
	OK(sg_prim_set_texture(s, p, SG_NULL_TEXTURE));
	EXPECT(SG_ESTALE, sg_prim_set_texture(s, SG_NULL_PRIM, t));
	EXPECT(SG_EINVAL, sg_prim_set_texture(NULL, p, t));
	OK(sg_texture_destroy(s, t));
	EXPECT(SG_ESTALE, sg_prim_set_texture(s, p, t));
	OK(sg_prim_destroy(s, p));
}

static void test_bounds(void **state)
{
	sg_scene *s = *state;
	sg_prim p;
	float pos[9] = {-1, 2, 0, 3, -4, 5, 0, 0, -6}, mn[3] = {7, 7, 7}, mx[3] = {7, 7, 7};
	OK(sg_prim_create(s, SG_TRIANGLES, &p));
	EXPECT(SG_ENOENT, sg_prim_get_bounds(s, p, mn, mx));
	assert_true(mn[0] == 7 && mx[0] == 7); /* untouched */
	OK(sg_prim_set_array(s, p, SG_ATTR_NORMAL, pos, 3, SG_COPY, NULL, NULL)); /* not positions */
	EXPECT(SG_ENOENT, sg_prim_get_bounds(s, p, mn, mx));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 3, SG_COPY, NULL, NULL));
	OK(sg_prim_get_bounds(s, p, mn, mx));
	assert_true(mn[0] == -1 && mn[1] == -4 && mn[2] == -6 && mx[0] == 3 && mx[1] == 2 && mx[2] == 5);
	EXPECT(SG_EINVAL, sg_prim_get_bounds(s, p, NULL, mx));
	EXPECT(SG_EINVAL, sg_prim_get_bounds(s, p, mn, NULL));
	EXPECT(SG_ESTALE, sg_prim_get_bounds(s, SG_NULL_PRIM, mn, mx));
	EXPECT(SG_EINVAL, sg_prim_get_bounds(NULL, p, mn, mx));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, NULL, 0, SG_COPY, NULL, NULL));
	EXPECT(SG_ENOENT, sg_prim_get_bounds(s, p, mn, mx));
	OK(sg_prim_destroy(s, p));
}

/* ---------------------------------------------------------- borrowed */
static void test_borrow_replace_destroy(void **state)
{
	sg_scene *s = *state;
	sg_prim p;
	float *a = malloc(6 * sizeof *a), *b = malloc(6 * sizeof *b), out[6];
	float nrm[6] = {0, 0, 1, 0, 0, 1}, e[3] = {9, 9, 9};
	struct sgt_freecount fa = {0}, fb = {0};
	int i;
	for (i = 0; i < 6; i++)
		a[i] = b[i] = (float)i;
	fa.expect = a;
	fb.expect = b;
	OK(sg_prim_create(s, SG_LINES, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, a, 2, SG_BORROW, sgt_count_free, &fa));
	OK(sg_prim_read_array(s, p, SG_ATTR_POSITION, 0, out, 2));
	assert_memory_equal(out, a, sizeof out);
	/* Other edits clone the version; the borrowed array is shared, alive. */
	OK(sg_prim_set_array(s, p, SG_ATTR_NORMAL, nrm, 2, SG_COPY, NULL, NULL));
	OK(sg_prim_set_texture(s, p, SG_NULL_TEXTURE));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fa.calls, 0);
	/* Replaced: freed once the old versions are reclaimed, exactly once. */
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, b, 2, SG_BORROW, sgt_count_free, &fb));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fa.calls, 1);
	assert_int_equal(fa.wrong, 0);
	free(a);
	/* Edited: copy-on-write, the caller's array is never written. */
	OK(sg_prim_edit_array(s, p, SG_ATTR_POSITION, 1, e, 1));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fb.calls, 1);
	assert_true(b[3] == 3 && b[4] == 4 && b[5] == 5);
	OK(sg_prim_read_array(s, p, SG_ATTR_POSITION, 1, out, 1));
	assert_true(out[0] == 9);
	free(b);
	/* Destroyed: freed once reclaimed. */
	b = malloc(6 * sizeof *b);
	memcpy(b, nrm, sizeof nrm);
	fb = (struct sgt_freecount){.expect = b};
	OK(sg_prim_set_array(s, p, SG_ATTR_COLOR, b, 1, SG_BORROW, sgt_count_free, &fb));
	OK(sg_prim_destroy(s, p));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fb.calls, 1);
	assert_int_equal(fb.wrong, 0);
	free(b);
	/* A NULL free function is allowed: nothing is called. */
	OK(sg_prim_create(s, SG_LINES, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, nrm, 2, SG_BORROW, NULL, NULL));
	OK(sg_prim_destroy(s, p));
	OK(sg_scene_quiesce(s));
}

/* Every way the call can fail frees the borrowed data once, before it
 * returns. */
static void test_borrow_failures(void **state)
{
	sg_scene *s = *state;
	sg_prim p, dead;
	float pos[6] = {0, 0, 0, 1, 1, 1}, bad[3] = {NAN, 0, 0};
	struct sgt_freecount fc;
	OK(sg_prim_create(s, SG_LINES, &p));
	OK(sg_prim_create(s, SG_LINES, &dead));
	OK(sg_prim_destroy(s, dead));
#define FAILS(code, call)                                   \
	do {                                                \
		fc = (struct sgt_freecount){0};             \
		EXPECT(code, call);                         \
		assert_int_equal(fc.calls, 1);              \
		assert_int_equal(fc.wrong, 0);              \
	} while (0)
	FAILS(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_COUNT, pos, 2, SG_BORROW, sgt_count_free, &fc));
	FAILS(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 0, SG_BORROW, sgt_count_free, &fc));
	FAILS(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, UINT32_MAX, SG_BORROW, sgt_count_free, &fc));
	FAILS(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, bad, 1, SG_BORROW, sgt_count_free, &fc));
	FAILS(SG_ESTALE, sg_prim_set_array(s, dead, SG_ATTR_POSITION, pos, 2, SG_BORROW, sgt_count_free, &fc));
	FAILS(SG_ESTALE, sg_prim_set_array(s, SG_NULL_PRIM, SG_ATTR_POSITION, pos, 2, SG_BORROW, sgt_count_free, &fc));
	FAILS(SG_EINVAL, sg_prim_set_array(NULL, p, SG_ATTR_POSITION, pos, 2, SG_BORROW, sgt_count_free, &fc));
	OK(sg_read_begin(s));
	FAILS(SG_ESTATE, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, SG_BORROW, sgt_count_free, &fc));
	OK(sg_read_end(s));
	/* Inside a transaction a failed call frees at once too ... */
	OK(sg_txn_begin(s));
	FAILS(SG_ESTALE, sg_prim_set_array(s, dead, SG_ATTR_POSITION, pos, 2, SG_BORROW, sgt_count_free, &fc));
	/* ... and a successful one whose transaction aborts frees at the abort. */
	fc = (struct sgt_freecount){0};
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, SG_BORROW, sgt_count_free, &fc));
	OK(sg_prim_set_array(s, p, SG_ATTR_NORMAL, pos, 2, SG_COPY, NULL, NULL));
	assert_int_equal(fc.calls, 0);
	OK(sg_txn_abort(s));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fc.calls, 1);
	/* Replaced inside the same transaction, never published: freed once. */
	fc = (struct sgt_freecount){0};
	OK(sg_txn_begin(s));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, SG_BORROW, sgt_count_free, &fc));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	OK(sg_txn_commit(s));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fc.calls, 1);
	/* Mode is not BORROW: the free function is not ours to call. */
	fc = (struct sgt_freecount){0};
	EXPECT(SG_EINVAL, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, (sg_data_mode)5, sgt_count_free, &fc));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 2, SG_COPY, sgt_count_free, &fc));
	OK(sg_scene_quiesce(s));
	assert_int_equal(fc.calls, 0);
#undef FAILS
	OK(sg_prim_destroy(s, p));
}

/* Borrowed data still in use when the scene goes: freed by the destroy. */
static void test_borrow_scene_destroy(void **state)
{
	sg_scene *s = sgt_scene_new();
	sg_prim p;
	float pos[3] = {0, 0, 0};
	struct sgt_freecount fc = {0};
	(void)state;
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 1, SG_BORROW, sgt_count_free, &fc));
	OK(sg_scene_destroy(s));
	assert_int_equal(fc.calls, 1);
}

static void test_prim_in_reader_section(void **state)
{
	sg_scene *s = *state;
	sg_prim p, q = {0x77};
	float pos[3] = {0, 0, 0};
	uint64_t k;
	OK(sg_prim_create(s, SG_POINTS, &p));
	OK(sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	k = key(s, p);
	OK(sg_read_begin(s));
	EXPECT(SG_ESTATE, sg_prim_create(s, SG_POINTS, &q));
	EXPECT(SG_ESTATE, sg_prim_set_array(s, p, SG_ATTR_POSITION, pos, 1, SG_COPY, NULL, NULL));
	EXPECT(SG_ESTATE, sg_prim_edit_array(s, p, SG_ATTR_POSITION, 0, pos, 1));
	EXPECT(SG_ESTATE, sg_prim_set_texture(s, p, SG_NULL_TEXTURE));
	EXPECT(SG_ESTATE, sg_prim_destroy(s, p));
	assert_int_equal(key(s, p), k);
	OK(sg_read_end(s));
	assert_int_equal(q.id, 0x77);
	assert_int_equal(key(s, p), k);
	OK(sg_prim_destroy(s, p));
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, sgt_setup_scene, sgt_teardown_scene)
	const struct CMUnitTest tests[] = {
		T(test_create),          T(test_arrays_copy),   T(test_arrays_refused),
		T(test_edit_array),      T(test_keys),          T(test_set_texture),
		T(test_bounds),          T(test_borrow_replace_destroy), T(test_borrow_failures),
		cmocka_unit_test(test_borrow_scene_destroy), T(test_prim_in_reader_section),
	};
	return cmocka_run_group_tests_name("prim", tests, NULL, NULL);
}
