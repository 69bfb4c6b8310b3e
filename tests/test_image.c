/*
 * test_image.c — the sg_image API (sg/image.h): allocation, PNG round trip,
 * PNG errors, blit bounds, comparison, row flipping.
 *
 * Files go into a fresh directory from mkdtemp() under $TMPDIR (or /tmp),
 * removed with everything in it when the group ends.
 */
#if !defined(_GNU_SOURCE) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif

#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sgt.h"

static char tmpdir[PATH_MAX];

/* A path inside the group's temporary directory. */
static const char *tmp_path(const char *name)
{
	static char buf[PATH_MAX + 64];
	int n = snprintf(buf, sizeof buf, "%s/%s", tmpdir, name);
	assert_true(n > 0 && (size_t)n < sizeof buf);
	return buf;
}

static int group_setup(void **state)
{
	(void)state;
	const char *base = getenv("TMPDIR");
	if (base == NULL || base[0] == '\0')
		base = "/tmp";
	int n = snprintf(tmpdir, sizeof tmpdir, "%s/sg_test_image.XXXXXX", base);
	if (n <= 0 || (size_t)n >= sizeof tmpdir)
		return -1;
	if (mkdtemp(tmpdir) == NULL) {
		fprintf(stderr, "mkdtemp(%s): %s\n", tmpdir, strerror(errno));
		return -1;
	}
	return 0;
}

static int group_teardown(void **state)
{
	(void)state;
	DIR *d = opendir(tmpdir);
	if (d == NULL)
		return -1;
	struct dirent *e;
	char p[PATH_MAX + 300];
	while ((e = readdir(d)) != NULL) {
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name);
		if (unlink(p) != 0)
			rmdir(p); /* the directory test_read_directory made */
	}
	closedir(d);
	return rmdir(tmpdir) == 0 ? 0 : -1;
}

/* ---- helpers ---------------------------------------------------------- */

static unsigned char *px(sg_image *img, int x, int y)
{
	return img->rgba + 4 * ((size_t)y * (size_t)img->width + (size_t)x);
}

static void set_px(sg_image *img, int x, int y, unsigned r, unsigned g,
		   unsigned b, unsigned a)
{
	unsigned char *p = px(img, x, y);
	p[0] = (unsigned char)r;
	p[1] = (unsigned char)g;
	p[2] = (unsigned char)b;
	p[3] = (unsigned char)a;
}

/* Fills img with a pattern unique per pixel and channel, alpha included. */
static void fill_pattern(sg_image *img, unsigned seed)
{
	for (int y = 0; y < img->height; y++)
		for (int x = 0; x < img->width; x++)
			set_px(img, x, y, (unsigned)(x * 7 + seed),
			       (unsigned)(y * 13 + seed * 3),
			       (unsigned)(x * y + seed * 5),
			       (unsigned)(255 - ((x + y + seed) & 63)));
}

/* Deterministic noise, so the PNG compresses badly and is large enough to
 * be cut in many places. */
static void fill_noise(sg_image *img, uint32_t seed)
{
	size_t n = (size_t)img->width * (size_t)img->height * 4;
	for (size_t i = 0; i < n; i++) {
		seed = seed * 1664525u + 1013904223u;
		img->rgba[i] = (unsigned char)(seed >> 24);
	}
}

static void write_bytes(const char *path, const void *data, size_t len)
{
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	if (len > 0)
		assert_int_equal(fwrite(data, 1, len, f), len);
	assert_int_equal(fclose(f), 0);
}

static unsigned char *read_bytes(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	assert_non_null(f);
	assert_int_equal(fseek(f, 0, SEEK_END), 0);
	long sz = ftell(f);
	assert_true(sz > 0);
	rewind(f);
	unsigned char *buf = malloc((size_t)sz);
	assert_non_null(buf);
	assert_int_equal(fread(buf, 1, (size_t)sz, f), (size_t)sz);
	fclose(f);
	*len = (size_t)sz;
	return buf;
}

/* read_png must fail with SG_EIO and leave `out` exactly as it was. */
static void assert_read_fails_eio(const char *path)
{
	sg_image out = {.width = 123, .height = 456, .rgba = NULL};
	EXPECT(SG_EIO, sg_image_read_png(&out, path));
	assert_int_equal(out.width, 123);
	assert_int_equal(out.height, 456);
	assert_null(out.rgba);
}

/* ---- alloc / free ----------------------------------------------------- */

static void test_alloc_free(void **state)
{
	(void)state;
	sg_image img = {0};
	OK(sg_image_alloc(&img, 5, 3));
	assert_int_equal(img.width, 5);
	assert_int_equal(img.height, 3);
	assert_non_null(img.rgba);
	for (size_t i = 0; i < 5 * 3 * 4; i++)
		assert_int_equal(img.rgba[i], 0);
	img.rgba[5 * 3 * 4 - 1] = 0xff; /* the whole buffer is writable */

	sg_image_free(&img);
	assert_int_equal(img.width, 0);
	assert_int_equal(img.height, 0);
	assert_null(img.rgba);

	sg_image_free(&img); /* second free: a no-op */
	sg_image_free(NULL);

	sg_image one = {0};
	OK(sg_image_alloc(&one, 1, 1));
	sg_image_free(&one);
}

static void test_alloc_invalid(void **state)
{
	(void)state;
	sg_image img = {0};
	EXPECT(SG_EINVAL, sg_image_alloc(NULL, 4, 4));
	EXPECT(SG_EINVAL, sg_image_alloc(&img, 0, 4));
	EXPECT(SG_EINVAL, sg_image_alloc(&img, 4, 0));
	EXPECT(SG_EINVAL, sg_image_alloc(&img, -1, 4));
	EXPECT(SG_EINVAL, sg_image_alloc(&img, 4, INT_MIN));
	assert_int_equal(img.width, 0);
	assert_int_equal(img.height, 0);
	assert_null(img.rgba);
}

static void test_alloc_too_large(void **state)
{
	(void)state;
	/* 2^31 x 2^31 x 4 bytes is ~16 EiB: no allocator gives that. */
	sg_image img = {0};
	EXPECT(SG_ENOMEM, sg_image_alloc(&img, INT_MAX, INT_MAX));
	assert_int_equal(img.width, 0);
	assert_null(img.rgba);
}

/* ---- PNG -------------------------------------------------------------- */

static void test_png_round_trip(void **state)
{
	(void)state;
	static const int sizes[][2] = {{1, 1}, {5, 3}, {3, 5}, {257, 129}};
	for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
		sg_image a = {0}, b = {0};
		OK(sg_image_alloc(&a, sizes[k][0], sizes[k][1]));
		fill_pattern(&a, (unsigned)k);
		set_px(&a, 0, 0, 1, 2, 3, 0); /* fully transparent stays */
		const char *path = tmp_path("round_trip.png");
		OK(sg_image_write_png(&a, path));
		OK(sg_image_read_png(&b, path));
		assert_int_equal(b.width, a.width);
		assert_int_equal(b.height, a.height);
		assert_memory_equal(a.rgba, b.rgba,
				    (size_t)a.width * (size_t)a.height * 4);

		long nd = -1;
		int md = -1;
		OK(sg_image_compare(&a, &b, 0, &nd, &md));
		assert_int_equal(nd, 0);
		assert_int_equal(md, 0);
		sg_image_free(&a);
		sg_image_free(&b);
	}
}

static void test_png_write_errors(void **state)
{
	(void)state;
	sg_image img = {0};
	sg_image empty = {0};
	OK(sg_image_alloc(&img, 4, 4));

	EXPECT(SG_EINVAL, sg_image_write_png(NULL, tmp_path("x.png")));
	EXPECT(SG_EINVAL, sg_image_write_png(&img, NULL));
	EXPECT(SG_EINVAL, sg_image_write_png(&empty, tmp_path("x.png")));

	/* The directory does not exist: SG_EIO, errno says why. */
	errno = 0;
	EXPECT(SG_EIO, sg_image_write_png(&img, tmp_path("nodir/x.png")));
	assert_int_equal(errno, ENOENT);

	/* A directory is in the way. */
	const char *dir = tmp_path("isdir.png");
	assert_int_equal(mkdir(dir, 0700), 0);
	EXPECT(SG_EIO, sg_image_write_png(&img, dir));
	assert_int_equal(rmdir(tmp_path("isdir.png")), 0);

	/* /dev/full: open works, the write fails (ENOSPC) at the latest when
	 * fclose flushes.  The status must say so, and the device, not being
	 * a regular file the call created, must not be removed. */
	struct stat st;
	if (stat("/dev/full", &st) == 0 && S_ISCHR(st.st_mode) &&
	    access("/dev/full", W_OK) == 0) {
		errno = 0;
		EXPECT(SG_EIO, sg_image_write_png(&img, "/dev/full"));
		assert_int_equal(errno, ENOSPC);
		assert_int_equal(stat("/dev/full", &st), 0);
		assert_true(S_ISCHR(st.st_mode));
	}

	sg_image_free(&img);
}

static void test_png_read_missing(void **state)
{
	(void)state;
	assert_read_fails_eio(tmp_path("does_not_exist.png"));
	assert_read_fails_eio(tmp_path("no/such/dir.png"));

	sg_image out = {0};
	EXPECT(SG_EINVAL, sg_image_read_png(NULL, tmp_path("a.png")));
	EXPECT(SG_EINVAL, sg_image_read_png(&out, NULL));
	assert_null(out.rgba);
}

static void test_png_read_directory(void **state)
{
	(void)state;
	const char *dir = tmp_path("a_directory");
	assert_int_equal(mkdir(dir, 0700), 0);
	assert_read_fails_eio(tmp_path("a_directory"));
}

static void test_png_read_truncated(void **state)
{
	(void)state;
	sg_image img = {0};
	OK(sg_image_alloc(&img, 64, 48));
	fill_noise(&img, 42);
	const char *full = tmp_path("full.png");
	OK(sg_image_write_png(&img, full));
	sg_image_free(&img);

	size_t len = 0;
	unsigned char *bytes = read_bytes(tmp_path("full.png"), &len);
	assert_true(len > 1000);

	/* Cut inside the signature, the IHDR, the IDAT data, the IDAT CRC,
	 * just before IEND, and inside IEND's CRC. */
	const size_t cuts[] = {1,       7,       8,       20,      33,
			       40,      len / 4, len / 2, len - 20, len - 13,
			       len - 12, len - 4, len - 1};
	for (size_t k = 0; k < sizeof cuts / sizeof cuts[0]; k++) {
		const char *cut = tmp_path("truncated.png");
		write_bytes(cut, bytes, cuts[k]);
		assert_read_fails_eio(tmp_path("truncated.png"));
	}

	/* Bytes after a complete IEND are tolerated, as by most decoders. */
	unsigned char *longer = malloc(len + 5);
	assert_non_null(longer);
	memcpy(longer, bytes, len);
	memcpy(longer + len, "extra", 5);
	write_bytes(tmp_path("trailing.png"), longer, len + 5);
	sg_image out = {0};
	OK(sg_image_read_png(&out, tmp_path("trailing.png")));
	assert_int_equal(out.width, 64);
	assert_int_equal(out.height, 48);
	sg_image_free(&out);
	free(longer);
	free(bytes);
}

static void test_png_read_garbage(void **state)
{
	(void)state;
	/* Empty file. */
	write_bytes(tmp_path("empty.png"), "", 0);
	assert_read_fails_eio(tmp_path("empty.png"));

	/* Text. */
	static const char text[] = "this is not a PNG file, not even close\n";
	write_bytes(tmp_path("text.png"), text, sizeof text - 1);
	assert_read_fails_eio(tmp_path("text.png"));

	/* Random bytes, with and without a valid signature in front. */
	unsigned char junk[4096];
	uint32_t s = 7;
	for (size_t i = 0; i < sizeof junk; i++) {
		s = s * 1664525u + 1013904223u;
		junk[i] = (unsigned char)(s >> 24);
	}
	write_bytes(tmp_path("junk.png"), junk, sizeof junk);
	assert_read_fails_eio(tmp_path("junk.png"));
	static const unsigned char sig[8] = {0x89, 'P', 'N', 'G',
					     '\r', '\n', 0x1a, '\n'};
	memcpy(junk, sig, sizeof sig);
	write_bytes(tmp_path("sig_junk.png"), junk, sizeof junk);
	assert_read_fails_eio(tmp_path("sig_junk.png"));

	/* A valid file with one byte of its image data flipped: CRC error. */
	sg_image img = {0};
	OK(sg_image_alloc(&img, 32, 32));
	fill_pattern(&img, 3);
	OK(sg_image_write_png(&img, tmp_path("good.png")));
	sg_image_free(&img);
	size_t len = 0;
	unsigned char *bytes = read_bytes(tmp_path("good.png"), &len);
	bytes[len / 2] ^= 0x55;
	write_bytes(tmp_path("bitflip.png"), bytes, len);
	assert_read_fails_eio(tmp_path("bitflip.png"));
	free(bytes);
}

/* Other colour types, made by hand (Python zlib): 2x2 RGB8 and 2x1 GA8. */
static const unsigned char png_rgb_2x2[] = {
	0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00,
	0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00,
	0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0xfd, 0xd4, 0x9a, 0x73,
	0x00, 0x00, 0x00, 0x13, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63,
	0xf8, 0xcf, 0xc0, 0xc0, 0x00, 0xc2, 0x0c, 0xff, 0xb9, 0x44, 0xe4,
	0x00, 0x1a, 0x58, 0x03, 0x3a, 0x56, 0x63, 0xa2, 0x3c, 0x00, 0x00,
	0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
static const unsigned char png_ga_2x1[] = {
	0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00,
	0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00,
	0x00, 0x01, 0x08, 0x04, 0x00, 0x00, 0x00, 0x5e, 0x2b, 0xb7, 0x01,
	0x00, 0x00, 0x00, 0x0d, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63,
	0x48, 0x31, 0x3a, 0xf1, 0x1f, 0x00, 0x04, 0xba, 0x02, 0x5e, 0x6b,
	0x0e, 0x71, 0x04, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44,
	0xae, 0x42, 0x60, 0x82};

static void test_png_read_converts(void **state)
{
	(void)state;
	sg_image out = {0};
	write_bytes(tmp_path("rgb.png"), png_rgb_2x2, sizeof png_rgb_2x2);
	OK(sg_image_read_png(&out, tmp_path("rgb.png")));
	assert_int_equal(out.width, 2);
	assert_int_equal(out.height, 2);
	static const unsigned char want_rgb[16] = {
		255, 0, 0, 255, 0, 255, 0, 255, /* top row */
		0, 0, 255, 255, 10, 20, 30, 255};
	assert_memory_equal(out.rgba, want_rgb, sizeof want_rgb);
	sg_image_free(&out);

	write_bytes(tmp_path("ga.png"), png_ga_2x1, sizeof png_ga_2x1);
	OK(sg_image_read_png(&out, tmp_path("ga.png")));
	assert_int_equal(out.width, 2);
	assert_int_equal(out.height, 1);
	static const unsigned char want_ga[8] = {100, 100, 100, 50,
						 200, 200, 200, 255};
	assert_memory_equal(out.rgba, want_ga, sizeof want_ga);
	sg_image_free(&out);
}

/* ---- blit ------------------------------------------------------------- */

static void test_blit(void **state)
{
	(void)state;
	sg_image dst = {0}, src = {0};
	OK(sg_image_alloc(&dst, 6, 4));
	OK(sg_image_alloc(&src, 2, 3));
	fill_pattern(&src, 11);

	OK(sg_image_blit(&dst, 3, 1, &src));
	for (int y = 0; y < dst.height; y++)
		for (int x = 0; x < dst.width; x++) {
			int in = x >= 3 && x < 5 && y >= 1 && y < 4;
			if (in)
				assert_memory_equal(px(&dst, x, y),
						    px(&src, x - 3, y - 1), 4);
			else
				assert_memory_equal(px(&dst, x, y),
						    "\0\0\0\0", 4);
		}

	/* Touching the bottom-right corner exactly fits. */
	OK(sg_image_blit(&dst, 4, 1, &src));
	OK(sg_image_blit(&dst, 0, 0, &src));

	/* Compose a 2 x 2 wall of tiles and check each quadrant. */
	sg_image wall = {0}, tile[4] = {{0}};
	OK(sg_image_alloc(&wall, 8, 6));
	for (int t = 0; t < 4; t++) {
		OK(sg_image_alloc(&tile[t], 4, 3));
		fill_pattern(&tile[t], (unsigned)(t * 50));
		OK(sg_image_blit(&wall, (t % 2) * 4, (t / 2) * 3,
					       &tile[t]));
	}
	for (int t = 0; t < 4; t++) {
		for (int y = 0; y < 3; y++)
			assert_memory_equal(px(&wall, (t % 2) * 4, (t / 2) * 3 + y),
					    px(&tile[t], 0, y), 4 * 4);
		sg_image_free(&tile[t]);
	}
	sg_image_free(&wall);

	/* Out of bounds: SG_EINVAL and dst unchanged. */
	size_t n = (size_t)dst.width * (size_t)dst.height * 4;
	unsigned char *before = malloc(n);
	assert_non_null(before);
	memcpy(before, dst.rgba, n);
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 5, 0, &src));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 0, 2, &src));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, -1, 0, &src));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 0, -1, &src));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, INT_MAX, 0, &src));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 0, INT_MAX, &src));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, INT_MIN, INT_MIN, &src));
	/* src larger than dst. */
	sg_image big = {0};
	OK(sg_image_alloc(&big, 7, 1));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 0, 0, &big));
	sg_image_free(&big);
	assert_memory_equal(dst.rgba, before, n);
	free(before);

	/* NULL and empty images. */
	sg_image empty = {0};
	EXPECT(SG_EINVAL, sg_image_blit(NULL, 0, 0, &src));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 0, 0, NULL));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 0, 0, &empty));
	EXPECT(SG_EINVAL, sg_image_blit(&empty, 0, 0, &src));

	/* An image onto itself: only the identity fits. */
	OK(sg_image_blit(&dst, 0, 0, &dst));
	EXPECT(SG_EINVAL, sg_image_blit(&dst, 1, 0, &dst));

	sg_image_free(&dst);
	sg_image_free(&src);
}

/* ---- compare ---------------------------------------------------------- */

static void test_compare(void **state)
{
	(void)state;
	sg_image a = {0}, b = {0};
	OK(sg_image_alloc(&a, 4, 4));
	OK(sg_image_alloc(&b, 4, 4));
	fill_pattern(&a, 9);
	fill_pattern(&b, 9);

	long nd = -1;
	int md = -1;
	OK(sg_image_compare(&a, &b, 0, &nd, &md));
	assert_int_equal(nd, 0);
	assert_int_equal(md, 0);

	px(&b, 0, 0)[0] += 3;  /* red off by 3 */
	px(&b, 1, 2)[3] -= 10; /* alpha off by 10 (b below a) */
	px(&b, 3, 3)[1] ^= 1;  /* green off by 1 */
	px(&b, 3, 3)[2] ^= 2;  /* and blue by 2 in the same pixel */

	OK(sg_image_compare(&a, &b, 0, &nd, &md));
	assert_int_equal(nd, 3);
	assert_int_equal(md, 10);
	OK(sg_image_compare(&a, &b, 1, &nd, &md));
	assert_int_equal(nd, 3); /* pixel (3,3) is off by 2 in blue */
	OK(sg_image_compare(&a, &b, 2, &nd, &md));
	assert_int_equal(nd, 2);
	OK(sg_image_compare(&a, &b, 3, &nd, &md));
	assert_int_equal(nd, 1);
	assert_int_equal(md, 10);
	OK(sg_image_compare(&b, &a, 9, &nd, &md));
	assert_int_equal(nd, 1); /* symmetric */
	OK(sg_image_compare(&a, &b, 10, &nd, &md));
	assert_int_equal(nd, 0);
	assert_int_equal(md, 10);

	/* Extremes: 0 against 255 in every channel. */
	memset(a.rgba, 0, 64);
	memset(b.rgba, 255, 64);
	OK(sg_image_compare(&a, &b, 254, &nd, &md));
	assert_int_equal(nd, 16);
	assert_int_equal(md, 255);
	OK(sg_image_compare(&a, &b, 255, &nd, &md));
	assert_int_equal(nd, 0);

	/* The out-parameters are optional. */
	OK(sg_image_compare(&a, &b, 0, NULL, NULL));
	OK(sg_image_compare(&a, &b, 0, &nd, NULL));
	assert_int_equal(nd, 16);

	/* Size mismatch, bad tolerance, NULL: SG_EINVAL, outputs untouched. */
	sg_image c = {0};
	OK(sg_image_alloc(&c, 4, 5));
	nd = 777;
	md = 888;
	EXPECT(SG_EINVAL, sg_image_compare(&a, &c, 0, &nd, &md));
	EXPECT(SG_EINVAL, sg_image_compare(&c, &a, 0, &nd, &md));
	EXPECT(SG_EINVAL, sg_image_compare(&a, &b, -1, &nd, &md));
	EXPECT(SG_EINVAL, sg_image_compare(NULL, &b, 0, &nd, &md));
	EXPECT(SG_EINVAL, sg_image_compare(&a, NULL, 0, &nd, &md));
	assert_int_equal(nd, 777);
	assert_int_equal(md, 888);
	sg_image_free(&c);
	OK(sg_image_alloc(&c, 5, 4));
	EXPECT(SG_EINVAL, sg_image_compare(&a, &c, 0, &nd, &md));
	sg_image_free(&c);

	sg_image_free(&a);
	sg_image_free(&b);
}

/* ---- flip ------------------------------------------------------------- */

static void check_flip(int w, int h)
{
	sg_image a = {0}, b = {0};
	OK(sg_image_alloc(&a, w, h));
	OK(sg_image_alloc(&b, w, h));
	fill_noise(&a, (uint32_t)(w * 31 + h));
	size_t row = (size_t)w * 4;
	memcpy(b.rgba, a.rgba, row * (size_t)h);

	sg_image_flip_rows(&b);
	for (int y = 0; y < h; y++)
		assert_memory_equal(px(&b, 0, y), px(&a, 0, h - 1 - y), row);
	sg_image_flip_rows(&b); /* an involution */
	assert_memory_equal(a.rgba, b.rgba, row * (size_t)h);
	sg_image_free(&a);
	sg_image_free(&b);
}

static void test_flip_rows(void **state)
{
	(void)state;
	check_flip(1, 1);
	check_flip(3, 2);
	check_flip(3, 5);   /* odd: the middle row stays */
	check_flip(300, 4); /* rows wider than the swap buffer */
	check_flip(256, 3); /* exactly one swap buffer per row */

	sg_image empty = {0};
	sg_image_flip_rows(&empty);
	sg_image_flip_rows(NULL);
	assert_null(empty.rgba);
}

/* sg/status.h: every failing call sets sg_errmsg(); the image calls
 * did not.  Each failure must leave a message naming its call. */
static void test_failures_set_errmsg(void **state)
{
	sg_image a = {0}, b = {0}, empty = {0};
	long nd;
	int md;
	(void)state;
	EXPECT(SG_EINVAL, sg_image_alloc(NULL, 4, 4));
	assert_non_null(strstr(sg_errmsg(), "sg_image_alloc"));
	OK(sg_image_alloc(&a, 4, 4));
	OK(sg_image_alloc(&b, 8, 8));
	EXPECT(SG_EINVAL, sg_image_blit(&a, 0, 0, &b));
	assert_non_null(strstr(sg_errmsg(), "sg_image_blit"));
	EXPECT(SG_EINVAL, sg_image_compare(&a, &b, 0, &nd, &md));
	assert_non_null(strstr(sg_errmsg(), "sg_image_compare"));
	EXPECT(SG_EINVAL, sg_image_write_png(&empty, tmp_path("e.png")));
	assert_non_null(strstr(sg_errmsg(), "sg_image_write_png"));
	EXPECT(SG_EIO, sg_image_write_png(&a, "/nonexistent/dir/x.png"));
	assert_non_null(strstr(sg_errmsg(), "sg_image_write_png"));
	assert_int_equal(errno, ENOENT); /* errno survives the message */
	EXPECT(SG_EIO, sg_image_read_png(&empty, "/nonexistent/x.png"));
	assert_non_null(strstr(sg_errmsg(), "sg_image_read_png"));
	EXPECT(SG_EINVAL, sg_image_read_png(NULL, "x"));
	assert_non_null(strstr(sg_errmsg(), "sg_image_read_png"));
	sg_image_free(&a);
	sg_image_free(&b);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_alloc_free),
		cmocka_unit_test(test_alloc_invalid),
		cmocka_unit_test(test_alloc_too_large),
		cmocka_unit_test(test_png_round_trip),
		cmocka_unit_test(test_png_write_errors),
		cmocka_unit_test(test_png_read_missing),
		cmocka_unit_test(test_png_read_directory),
		cmocka_unit_test(test_png_read_truncated),
		cmocka_unit_test(test_png_read_garbage),
		cmocka_unit_test(test_png_read_converts),
		cmocka_unit_test(test_blit),
		cmocka_unit_test(test_compare),
		cmocka_unit_test(test_flip_rows),
		cmocka_unit_test(test_failures_set_errmsg),
	};
	return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
