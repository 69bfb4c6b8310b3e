/*
 * platform.c — choosing a pipe's platform, and what every platform shares:
 * the thread's current context, the GL table, the counters.
 */
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "platform.h"

static atomic_int contexts_alive, names_left;
/* The context current in this thread, as far as the library made it so. */
static _Thread_local struct sgi_plat *current;

void sgi_plat_count(int delta) { atomic_fetch_add(&contexts_alive, delta); }
int sgi_plat_contexts_alive(void) { return atomic_load(&contexts_alive); }
void sgi_plat_note_names_left(int n) { atomic_fetch_add(&names_left, n); }
int sgi_plat_names_left(void) { return atomic_load(&names_left); }

const char *sg_platform_name(sg_platform pl)
{
	static const char *const names[SG_PLATFORM_COUNT] = {"auto", "osmesa", "egl", "egl-device"};
	return (unsigned)pl < SG_PLATFORM_COUNT ? names[pl] : "?";
}

static const struct sgi_plat_ops *ops_of(sg_platform kind)
{
	return kind == SG_PLATFORM_OSMESA ? sgi_plat_osmesa : sgi_plat_egl;
}

/* The first hardware device, else the first software one; -1: none. */
static int egl_default_device(void)
{
	int n = sgi_plat_egl_devices(), i;
	for (i = 0; i < n; i++)
		if (!sgi_plat_egl_device_is_software(i))
			return i;
	return n > 0 ? 0 : -1;
}

static sg_status parse_env(const char *v, sg_platform *kind, int *device)
{
	char *end;
	long n;
	if (!strcmp(v, "auto"))
		*kind = SG_PLATFORM_AUTO;
	else if (!strcmp(v, "osmesa"))
		*kind = SG_PLATFORM_OSMESA;
	else if (!strcmp(v, "egl"))
		*kind = SG_PLATFORM_EGL_SURFACELESS;
	else if (!strcmp(v, "egl-device"))
		*kind = SG_PLATFORM_EGL_DEVICE, *device = -1;
	else if (!strncmp(v, "egl-device:", 11) && v[11] >= '0' && v[11] <= '9' &&
	         (n = strtol(v + 11, &end, 10), !*end) && n < 1 << 20)
		*kind = SG_PLATFORM_EGL_DEVICE, *device = (int)n;
	else
		return sgi_err(SG_EINVAL, "SG_PLATFORM=%s: use osmesa, egl, egl-device, egl-device:N or auto", v);
	return SG_OK;
}

sg_status sgi_plat_resolve(const sg_pipe_config *cfg, sg_platform *kind, int *device, const char *fn)
{
	const char *env = getenv("SG_PLATFORM");
	sg_status st;
	*kind = cfg->platform;
	*device = cfg->device;
	if ((unsigned)*kind >= SG_PLATFORM_COUNT || *device < -1)
		return sgi_err(SG_EINVAL, "%s: platform %d or device %d out of range", fn, (int)*kind, *device);
	if (env && *env && (st = parse_env(env, kind, device)))
		return st;
	switch (*kind) {
	case SG_PLATFORM_AUTO:
		if (!sgi_plat_osmesa && !sgi_plat_egl)
			return sgi_err(SG_EGL, "%s: this build has no GL platform", fn);
		return SG_OK;
	case SG_PLATFORM_OSMESA:
		if (!sgi_plat_osmesa)
			return sgi_err(SG_EGL, "%s: this build has no OSMesa (built with SG_OSMESA=OFF)", fn);
		*device = -1;
		return SG_OK;
	case SG_PLATFORM_EGL_SURFACELESS:
		if (!sgi_plat_egl)
			return sgi_err(SG_EGL, "%s: this build has no EGL", fn);
		if (!sgi_plat_egl_surfaceless())
			return sgi_err(SG_EGL, "%s: EGL has no surfaceless platform here", fn);
		*device = -1;
		return SG_OK;
	default: {
		int n;
		if (!sgi_plat_egl)
			return sgi_err(SG_EGL, "%s: this build has no EGL", fn);
		n = sgi_plat_egl_devices();
		if (n < 0)
			return sgi_err(SG_EGL, "%s: EGL has no device enumeration here", fn);
		if (*device >= n)
			return sgi_err(SG_EGL, "%s: no EGL device %d (%d found)", fn, *device, n);
		if (*device < 0 && (*device = egl_default_device()) < 0)
			return sgi_err(SG_EGL, "%s: no EGL device found", fn);
		return SG_OK;
	}
	}
}

static sg_status create_one(struct sgi_plat **out, sg_platform kind, int device, int w, int h, unsigned char *buf)
{
	struct sgi_plat *pl;
	const char *missing;
	sg_status st;
	if (!(pl = sgi_calloc(1, sizeof *pl)))
		return sgi_err(SG_ENOMEM, "sg_pipe_create");
	pl->ops = ops_of(kind);
	pl->kind = kind;
	pl->device = device;
	pl->width = w;
	pl->height = h;
	if (current) { /* another platform's context may be current here */
		current->ops->release(current);
		current = NULL;
	}
	/* The table first: create() uses it for the framebuffer object. */
	if ((missing = sgi_gl_load(&pl->gl, pl->ops->get_proc))) {
		sgi_free(pl);
		return sgi_err(SG_EGL, "sg_pipe_create: %s has no %s", pl->ops->name, missing);
	}
	if ((st = pl->ops->create(pl, device, buf))) {
		sgi_free(pl);
		return st;
	}
	current = pl;
	sgi_plat_count(1);
	*out = pl;
	return SG_OK;
}

sg_status sgi_plat_create(struct sgi_plat **out, sg_platform kind, int device, int w, int h, unsigned char *buf)
{
	sg_status st = SG_EGL;
	int hw;
	if (kind != SG_PLATFORM_AUTO)
		return create_one(out, kind, device, w, h, buf);
	/* A hardware device, then EGL on llvmpipe, then OSMesa: the first that
	 * gives a context. */
	if (sgi_plat_egl) {
		hw = egl_default_device();
		if (hw >= 0 && !sgi_plat_egl_device_is_software(hw) &&
		    (st = create_one(out, SG_PLATFORM_EGL_DEVICE, hw, w, h, buf)) == SG_OK)
			return SG_OK;
		if (sgi_plat_egl_surfaceless() &&
		    (st = create_one(out, SG_PLATFORM_EGL_SURFACELESS, -1, w, h, buf)) == SG_OK)
			return SG_OK;
		if (hw >= 0 && sgi_plat_egl_device_is_software(hw) &&
		    (st = create_one(out, SG_PLATFORM_EGL_DEVICE, hw, w, h, buf)) == SG_OK)
			return SG_OK;
	}
	if (sgi_plat_osmesa)
		return create_one(out, SG_PLATFORM_OSMESA, -1, w, h, buf);
	return st ? st : sgi_err(SG_EGL, "sg_pipe_create: no GL platform gives a context here");
}

void sgi_plat_make_current(struct sgi_plat *pl)
{
	if (current == pl)
		return;
	if (current)
		current->ops->release(current);
	pl->ops->make_current(pl);
	current = pl;
}

void sgi_plat_destroy(struct sgi_plat *pl)
{
	if (!pl)
		return;
	sgi_plat_make_current(pl);
	pl->ops->destroy(pl);
	current = NULL;
	sgi_plat_count(-1);
	sgi_free(pl);
}
