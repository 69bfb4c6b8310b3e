/**
 * @file
 * sg/image.h — RGBA8 images in memory and as PNG files.
 *
 * The renderer reads its frames back as sg_image values; tests compare them
 * with golden images, the tiled-wall examples compose tiles into one picture
 * with sg_image_blit(), and benchmarks write them out as PNG files.
 *
 * Layout: 4 bytes per pixel in the order R, G, B, A, rows top-down (row 0 is
 * the top of the picture), tightly packed: pixel (x, y) starts at byte
 * 4 * ((size_t)y * width + x).  OpenGL and OSMesa hand out rows bottom-up by
 * default; sg_image_flip_rows() converts in place.
 *
 * Ownership: an sg_image whose rgba is not NULL owns that buffer, allocated
 * by sg_image_alloc() or sg_image_read_png() and released by
 * sg_image_free().  The struct itself is the caller's (stack, static or
 * embedded); the functions here never allocate or free the struct.
 * A zero-initialised sg_image ({0}) is "empty": it owns nothing and may be
 * passed to sg_image_free(), sg_image_alloc() and sg_image_read_png().
 *
 * Status: the calls that can fail return a status code from sg/status.h as
 * an int.  As everywhere in the library, a call that returns anything but
 * SG_OK has changed nothing the caller can see: the images and the
 * out-parameters are as they were and nothing stays allocated.  (The one
 * exception is the file system: a failed sg_image_write_png() removes what it
 * wrote, so a file that existed at that path before the call is gone.)
 *
 * Threads: there is no global or hidden state; every call is reentrant.
 * Calls on different images may run concurrently in any threads.  Calls that
 * only read an image (write_png, compare, the source of blit) may run
 * concurrently on the same image; a call that writes an image (alloc, free,
 * read_png, flip_rows, the destination of blit) needs the caller to exclude
 * every other access to that image for its duration.
 */
#ifndef SG_IMAGE_H
#define SG_IMAGE_H

#include "sg/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** An RGBA8 image in memory (layout and ownership above). */
typedef struct sg_image {
	int width;           /**< pixels per row, > 0 when rgba != NULL */
	int height;          /**< rows, > 0 when rgba != NULL */
	unsigned char *rgba; /**< width * height * 4 bytes, rows top-down */
} sg_image;

/**
 * Allocates a w x h image with every byte zero (transparent black).
 *
 * `img` must be empty (zeroed, or released by sg_image_free()): a buffer it
 * already owns is not freed and would leak.  Both w and h must be > 0.
 *
 * Returns SG_OK; SG_EINVAL for a NULL img or a non-positive size; SG_ENOMEM
 * when the buffer cannot be allocated (also when w * h * 4 bytes exceeds
 * PTRDIFF_MAX, the largest object C allows).  On failure *img is unchanged.
 */
sg_status sg_image_alloc(sg_image *img, int w, int h);

/**
 * Releases the buffer `img` owns and resets it to empty (width = height = 0,
 * rgba = NULL), so a second call, or a call on an empty image, does nothing.
 * NULL is accepted.
 */
void sg_image_free(sg_image *img);

/**
 * Writes `img` to `path` as an 8-bit RGBA PNG (colour type 6, no interlace),
 * replacing any file there.  The whole file is encoded in memory first, so
 * an encoder failure touches nothing on disk; when writing or closing the
 * file fails, the partial file is removed (only if path names a regular
 * file: a device such as /dev/stdout is written to but never removed).
 *
 * Returns SG_OK; SG_EINVAL for NULL arguments or an empty image; SG_ENOMEM
 * when the encoder runs out of memory; SG_EIO when the file cannot be
 * created, written or closed (errno then tells why) or encoding fails.
 */
sg_status sg_image_write_png(const sg_image *img, const char *path);

/**
 * Reads the PNG file at `path` into `out`, converting any PNG colour type and
 * bit depth to RGBA8 (tRNS transparency is applied; no gamma correction, so
 * a file written by sg_image_write_png() reads back byte for byte).
 *
 * `out` must be empty, as for sg_image_alloc().  On success it owns a new
 * buffer.  Every chunk's CRC and the zlib stream's checksum are checked.
 *
 * Returns SG_OK; SG_EINVAL for NULL arguments; SG_ENOMEM when the decoded
 * image cannot be allocated; SG_EIO when the file is missing or unreadable,
 * or is not a PNG, or is truncated (anywhere, even inside IEND's CRC),
 * malformed or fails a checksum; bytes after IEND are ignored.  On
 * failure *out is unchanged and nothing is allocated.
 */
sg_status sg_image_read_png(sg_image *out, const char *path);

/**
 * Copies all of `src` into `dst` with src's top-left pixel at column x, row y
 * of dst (top-left origin, rows top-down, as everywhere here).  The bytes are
 * copied as they are, alpha included: no blending.  Used to compose the
 * tiles of a display wall into one picture.
 *
 * src must fit entirely: 0 <= x, 0 <= y, x + src->width <= dst->width and
 * y + src->height <= dst->height; there is no clipping, since a tile that
 * does not fit is a bug in the wall's layout, not something to hide.
 * dst and src may be the same image only as a no-op (same size, x = y = 0);
 * their buffers must not otherwise overlap.
 *
 * Returns SG_OK; SG_EINVAL for NULL or empty images or when src does not
 * fit, dst then unchanged.
 */
sg_status sg_image_blit(sg_image *dst, int x, int y, const sg_image *src);

/**
 * Compares two images of the same size pixel by pixel.  A pixel differs
 * when any of its four channels (alpha included) differs by more than
 * `tolerance` (so tolerance 0 asks for exact equality).
 *
 * On SG_OK, *ndiff (if ndiff is not NULL) is the number of differing pixels
 * and *maxdiff (if maxdiff is not NULL) the largest absolute difference of
 * any channel of any pixel, within the tolerance or not (0 for identical
 * images).  Golden-image tests use the pair: "at most ndiff pixels off, none
 * by more than maxdiff", since llvmpipe's output varies slightly with CPU
 * features.
 *
 * Returns SG_OK; SG_EINVAL for NULL or empty images, a negative tolerance or
 * images of different sizes, the out-parameters then unchanged.
 */
sg_status sg_image_compare(const sg_image *a, const sg_image *b, int tolerance,
		     long *ndiff, int *maxdiff);

/**
 * Reverses the order of the rows of `img` in place: converts the bottom-up
 * rows that glReadPixels and OSMesa (by default) produce to top-down, or
 * back.  Allocates nothing, so it cannot fail.  NULL and empty images are
 * accepted and left alone.
 */
void sg_image_flip_rows(sg_image *img);

#ifdef __cplusplus
}
#endif
#endif
