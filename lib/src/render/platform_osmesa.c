/*
 * platform_osmesa.c — OSMesa contexts: the pipe's colour buffer is the
 * image itself (llvmpipe writes it at glFinish), so reading back is free
 * and the next frame is drawn into the next buffer (shared notes on
 * OSMesa).  Built when the build has OSMesa (cmake/platform.cmake).
 */
#include "platform.h" /* first: GL's prototypes (gl_fns.h) */

#include <GL/osmesa.h>

struct osm {
	OSMesaContext ctx;
	unsigned char *buf; /* the buffer it draws into */
};

static sg_status osm_create(struct sgi_plat *pl, int device, unsigned char *buf)
{
	struct osm *o = sgi_calloc(1, sizeof *o);
	(void)device;
	if (!o)
		return sgi_err(SG_ENOMEM, "sg_pipe_create");
	if (!(o->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, NULL))) {
		sgi_free(o);
		return sgi_err(SG_EGL, "sg_pipe_create: OSMesaCreateContextExt failed");
	}
	if (!OSMesaMakeCurrent(o->ctx, buf, GL_UNSIGNED_BYTE, pl->width, pl->height)) {
		OSMesaDestroyContext(o->ctx);
		sgi_free(o);
		return sgi_err(SG_EGL, "sg_pipe_create: OSMesaMakeCurrent failed");
	}
	/* Rows top-down, as sg_image has them. */
	OSMesaPixelStore(OSMESA_Y_UP, 0);
	o->buf = buf;
	pl->impl = o;
	return SG_OK;
}

static void osm_make_current(struct sgi_plat *pl)
{
	struct osm *o = pl->impl;
	OSMesaMakeCurrent(o->ctx, o->buf, GL_UNSIGNED_BYTE, pl->width, pl->height);
}

static void osm_release(struct sgi_plat *pl)
{
	(void)pl;
	OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
}

static void osm_destroy(struct sgi_plat *pl)
{
	struct osm *o = pl->impl;
	pl->gl.Finish();
	/* Released before it is destroyed, in the thread that used it. */
	OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
	OSMesaDestroyContext(o->ctx);
	sgi_free(o);
	pl->impl = NULL;
}

static void osm_read_image(struct sgi_plat *pl, unsigned char *rgba)
{
	(void)rgba; /* the buffer it drew into */
	pl->gl.Finish();
}

static void osm_retarget(struct sgi_plat *pl, unsigned char *rgba)
{
	struct osm *o = pl->impl;
	if (o->buf == rgba)
		return;
	o->buf = rgba;
	OSMesaMakeCurrent(o->ctx, rgba, GL_UNSIGNED_BYTE, pl->width, pl->height);
}

static void *osm_get_proc(const char *name) { return (void *)OSMesaGetProcAddress(name); }

static const struct sgi_plat_ops ops = {
	.name = "OSMesa",
	.create = osm_create,
	.make_current = osm_make_current,
	.release = osm_release,
	.destroy = osm_destroy,
	.read_image = osm_read_image,
	.retarget = osm_retarget,
	.get_proc = osm_get_proc,
};
const struct sgi_plat_ops *const sgi_plat_osmesa = &ops;
