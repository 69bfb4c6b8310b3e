/*
 * image.c — RGBA8 images in memory and as PNG files (libspng).
 * The contract of every call is in sg/image.h.
 */
#if !defined(_GNU_SOURCE) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200809L
#endif

#include "sg/image.h"

#include <errno.h>
#include <limits.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include <spng.h>

#include "internal.h" /* sgi_err: the message behind every failing status */

/* sgi_err keeping errno: sg_image_write_png's caller reads it. */
static sg_status fail(sg_status code, const char *fn, const char *why)
{
	int e = errno;
	sgi_err(code, "%s: %s", fn, why);
	errno = e;
	return code;
}

/* Bytes of a w x h RGBA8 image, or 0 when no object that large can exist:
 * C needs pointer differences within an object to fit a ptrdiff_t, and
 * glibc's allocators refuse anything above PTRDIFF_MAX anyway. */
static size_t image_bytes(int w, int h)
{
	if (w <= 0 || h <= 0)
		return 0;
	if ((size_t)w > (size_t)PTRDIFF_MAX / 4 / (size_t)h)
		return 0;
	return (size_t)w * (size_t)h * 4;
}

static int image_ok(const sg_image *img)
{
	return img != NULL && img->rgba != NULL && img->width > 0 &&
	       img->height > 0;
}

/* libspng's codes: running out of memory is ours to report, the rest is I/O
 * or a malformed file. */
static int status_from_spng(int err)
{
	return err == SPNG_EMEM ? SG_ENOMEM : SG_EIO;
}

sg_status sg_image_alloc(sg_image *img, int w, int h)
{
	if (img == NULL || w <= 0 || h <= 0)
		return fail(SG_EINVAL, "sg_image_alloc", "img is NULL or the size is not positive");
	size_t n = image_bytes(w, h);
	if (n == 0)
		return fail(SG_ENOMEM, "sg_image_alloc", "w * h * 4 bytes exceed PTRDIFF_MAX");
	unsigned char *p = calloc(n, 1);
	if (p == NULL)
		return fail(SG_ENOMEM, "sg_image_alloc", "no memory for the pixels");
	img->width = w;
	img->height = h;
	img->rgba = p;
	return SG_OK;
}

sg_status sgi_image_fit(sg_image *img, int w, int h)
{
	if (img->rgba && img->width == w && img->height == h)
		return SG_OK;
	sg_image_free(img);
	return sg_image_alloc(img, w, h);
}

void sg_image_free(sg_image *img)
{
	if (img == NULL)
		return;
	free(img->rgba);
	img->rgba = NULL;
	img->width = 0;
	img->height = 0;
}

sg_status sg_image_write_png(const sg_image *img, const char *path)
{
	if (!image_ok(img) || path == NULL)
		return fail(SG_EINVAL, "sg_image_write_png", "NULL argument or empty image");
	size_t n = image_bytes(img->width, img->height);
	if (n == 0)
		return fail(SG_EINVAL, "sg_image_write_png", "image size out of range");

	/* Encode into memory first: an encoder failure then leaves the file
	 * system alone, and the file's I/O errors are all ours to see. */
	spng_ctx *ctx = spng_ctx_new(SPNG_CTX_ENCODER);
	if (ctx == NULL)
		return fail(SG_ENOMEM, "sg_image_write_png", "no memory for the encoder");
	struct spng_ihdr ihdr = {
		.width = (uint32_t)img->width,
		.height = (uint32_t)img->height,
		.bit_depth = 8,
		.color_type = SPNG_COLOR_TYPE_TRUECOLOR_ALPHA,
		.compression_method = 0,
		.filter_method = 0,
		.interlace_method = SPNG_INTERLACE_NONE,
	};
	void *png = NULL;
	size_t png_len = 0;
	int err = spng_set_option(ctx, SPNG_ENCODE_TO_BUFFER, 1);
	if (err == 0)
		err = spng_set_ihdr(ctx, &ihdr);
	if (err == 0)
		err = spng_encode_image(ctx, img->rgba, n, SPNG_FMT_PNG,
					SPNG_ENCODE_FINALIZE);
	if (err == 0)
		png = spng_get_png_buffer(ctx, &png_len, &err);
	spng_ctx_free(ctx);
	if (png == NULL) {
		/* err can be 0 here only if libspng misbehaves. */
		return fail(err != 0 ? status_from_spng(err) : SG_EIO, "sg_image_write_png",
			    err != 0 ? spng_strerror(err) : "encoder failed");
	}

	int status = SG_OK;
	FILE *f = fopen(path, "wb");
	if (f == NULL) {
		status = SG_EIO;
	} else {
		/* Remove only what we made: never a device or a FIFO someone
		 * pointed us at (/dev/stdout, /dev/full). */
		struct stat st;
		int regular = fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode);
		int saved_errno = 0;
		if (fwrite(png, 1, png_len, f) != png_len) {
			status = SG_EIO;
			saved_errno = errno;
		}
		/* fclose flushes: a full disk often shows only here. */
		if (fclose(f) != 0 && status == SG_OK) {
			status = SG_EIO;
			saved_errno = errno;
		}
		if (status != SG_OK) {
			if (regular)
				remove(path);
			errno = saved_errno;
		}
	}
	free(png); /* spng_get_png_buffer hands over a malloc()ed buffer */
	if (status != SG_OK)
		return fail(status, "sg_image_write_png", strerror(errno));
	return status;
}

/*
 * libspng 0.7 accepts a file whose IEND chunk lacks (part of) its CRC: a
 * file cut in its last 4 bytes decodes "successfully".  IEND is always the
 * same 12 bytes (length 0, "IEND", CRC ae426082) and libspng reads the
 * stream exactly, never ahead, so after it is done the 12 bytes before the
 * stream position must be that chunk.  Bytes after IEND are still allowed.
 */
static int iend_complete(FILE *f)
{
	static const unsigned char iend[12] = {0,    0,    0,    0,
					       'I',  'E',  'N',  'D',
					       0xae, 0x42, 0x60, 0x82};
	unsigned char tail[12];
	long pos = ftell(f);
	if (pos < (long)(8 + 25 + sizeof iend)) /* signature, IHDR, IEND */
		return 0;
	if (fseek(f, pos - (long)sizeof iend, SEEK_SET) != 0)
		return 0;
	if (fread(tail, 1, sizeof tail, f) != sizeof tail)
		return 0;
	return memcmp(tail, iend, sizeof iend) == 0;
}

sg_status sg_image_read_png(sg_image *out, const char *path)
{
	if (out == NULL || path == NULL)
		return fail(SG_EINVAL, "sg_image_read_png", "NULL argument");

	FILE *f = fopen(path, "rb");
	if (f == NULL)
		return fail(SG_EIO, "sg_image_read_png", strerror(errno));
	spng_ctx *ctx = spng_ctx_new(0);
	if (ctx == NULL) {
		fclose(f);
		return fail(SG_ENOMEM, "sg_image_read_png", "no memory for the decoder");
	}

	unsigned char *buf = NULL;
	struct spng_ihdr ihdr;
	size_t n = 0;
	int status = SG_OK;
	/* A bad CRC in any chunk, critical or ancillary, makes the file
	 * malformed (libspng would silently drop bad ancillary chunks). */
	int err = spng_set_crc_action(ctx, SPNG_CRC_ERROR, SPNG_CRC_ERROR);
	if (err == 0)
		err = spng_set_png_file(ctx, f);
	if (err == 0)
		err = spng_get_ihdr(ctx, &ihdr);
	if (err == 0)
		err = spng_decoded_image_size(ctx, SPNG_FMT_RGBA8, &n);
	if (err == SPNG_EOVERFLOW) {
		status = SG_ENOMEM;
		goto out;
	}
	if (err != 0) {
		status = status_from_spng(err);
		goto out;
	}
	/* PNG limits each dimension to 2^31 - 1, which fits an int; check
	 * anyway, and that libspng's size is what sg_image means. */
	if (ihdr.width == 0 || ihdr.height == 0 || ihdr.width > INT_MAX ||
	    ihdr.height > INT_MAX ||
	    n != image_bytes((int)ihdr.width, (int)ihdr.height)) {
		status = SG_EIO;
		goto out;
	}
	buf = malloc(n);
	if (buf == NULL) {
		status = SG_ENOMEM;
		goto out;
	}
	err = spng_decode_image(ctx, buf, n, SPNG_FMT_RGBA8, SPNG_DECODE_TRNS);
	/* Read on to IEND, so a file cut after its image data is still
	 * reported as truncated. */
	if (err == 0)
		err = spng_decode_chunks(ctx);
	if (err != 0) {
		status = status_from_spng(err);
		goto out;
	}
	if (!iend_complete(f))
		status = SG_EIO;

out:
	spng_ctx_free(ctx);
	fclose(f); /* read-only: nothing to lose on close */
	if (status != SG_OK) {
		free(buf);
		return fail(status, "sg_image_read_png",
			    err != 0 ? spng_strerror(err) : status == SG_ENOMEM ? "image too large" : "malformed or truncated PNG");
	}
	out->width = (int)ihdr.width;
	out->height = (int)ihdr.height;
	out->rgba = buf;
	return SG_OK;
}

sg_status sg_image_blit(sg_image *dst, int x, int y, const sg_image *src)
{
	if (!image_ok(dst) || !image_ok(src))
		return fail(SG_EINVAL, "sg_image_blit", "NULL or empty image");
	/* Written so that nothing overflows an int. */
	if (x < 0 || y < 0 || src->width > dst->width ||
	    src->height > dst->height || x > dst->width - src->width ||
	    y > dst->height - src->height)
		return fail(SG_EINVAL, "sg_image_blit", "source does not fit the destination there");
	if (dst == src)
		return SG_OK; /* fits only as the identity copy */

	size_t row = (size_t)src->width * 4;
	size_t dst_stride = (size_t)dst->width * 4;
	unsigned char *d = dst->rgba + (size_t)y * dst_stride + (size_t)x * 4;
	const unsigned char *s = src->rgba;
	for (int r = 0; r < src->height; r++) {
		memcpy(d, s, row);
		d += dst_stride;
		s += row;
	}
	return SG_OK;
}

sg_status sg_image_compare(const sg_image *a, const sg_image *b, int tolerance,
		     long *ndiff, int *maxdiff)
{
	if (!image_ok(a) || !image_ok(b) || tolerance < 0)
		return fail(SG_EINVAL, "sg_image_compare", "NULL or empty image, or negative tolerance");
	if (a->width != b->width || a->height != b->height)
		return fail(SG_EINVAL, "sg_image_compare", "sizes differ");

	size_t npix = (size_t)a->width * (size_t)a->height;
	const unsigned char *pa = a->rgba;
	const unsigned char *pb = b->rgba;
	long count = 0;
	int worst = 0;
	for (size_t i = 0; i < npix; i++, pa += 4, pb += 4) {
		int pixel_worst = 0;
		for (int c = 0; c < 4; c++) {
			int d = (int)pa[c] - (int)pb[c];
			if (d < 0)
				d = -d;
			if (d > pixel_worst)
				pixel_worst = d;
		}
		if (pixel_worst > tolerance)
			count++;
		if (pixel_worst > worst)
			worst = pixel_worst;
	}
	if (ndiff != NULL)
		*ndiff = count;
	if (maxdiff != NULL)
		*maxdiff = worst;
	return SG_OK;
}

void sg_image_flip_rows(sg_image *img)
{
	if (!image_ok(img))
		return;
	size_t row = (size_t)img->width * 4;
	unsigned char tmp[1024];
	unsigned char *top = img->rgba;
	unsigned char *bot = img->rgba + (size_t)(img->height - 1) * row;
	for (; top < bot; top += row, bot -= row) {
		/* Swap through a small stack buffer, so this never allocates. */
		for (size_t off = 0; off < row; off += sizeof tmp) {
			size_t len = row - off < sizeof tmp ? row - off : sizeof tmp;
			memcpy(tmp, top + off, len);
			memcpy(top + off, bot + off, len);
			memcpy(bot + off, tmp, len);
		}
	}
}
