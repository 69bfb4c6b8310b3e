/*
 * platform.h — where a pipe's GL context comes from: OSMesa, or EGL
 * (surfaceless, or a device).  Nothing above the pipe knows which; the pipe
 * knows only this interface, its GL table and, for the published image,
 * that read_image leaves the finished frame in a buffer.
 *
 * A platform context is created, used, released and destroyed in one
 * thread (shared notes on OSMesa); make-current is tracked per thread here,
 * so that pipes of different platforms can take turns in one thread (Mesa's
 * OSMesa and EGL share the GL dispatch, but each keeps its own idea of what
 * is current: the one that is current is released before another is made
 * current).
 */
#ifndef SGI_PLATFORM_H
#define SGI_PLATFORM_H

#include "gl_fns.h"
#include "internal.h"
#include "sg/pipe.h"

struct sgi_plat;

/* One platform's implementation (platform_osmesa.c, platform_egl.c). */
struct sgi_plat_ops {
	const char *name;
	/* Creates the context for a w x h image and makes it current (buf: the
	 * w*h*4 bytes the first frame goes to); sets pl->impl. */
	sg_status (*create)(struct sgi_plat *pl, int device, unsigned char *buf);
	void (*make_current)(struct sgi_plat *pl);
	void (*release)(struct sgi_plat *pl); /* nothing current in this thread */
	void (*destroy)(struct sgi_plat *pl); /* current on entry; frees impl */
	/* The finished frame's pixels, rows top-down, end up in rgba (OSMesa: the
	 * buffer it drew into, after glFinish; EGL: read back from the FBO). */
	void (*read_image)(struct sgi_plat *pl, unsigned char *rgba);
	/* The next frame goes to rgba (OSMesa draws there; EGL ignores it). */
	void (*retarget)(struct sgi_plat *pl, unsigned char *rgba);
	void *(*get_proc)(const char *name);
};

struct sgi_plat {
	const struct sgi_plat_ops *ops;
	sg_platform kind;   /* as resolved: never SG_PLATFORM_AUTO */
	int device;         /* the EGL device index used, -1 otherwise */
	int width, height;
	struct sgi_gl gl;    /* this context's entry points */
	void *impl;
};

/* The platforms this build has; NULL where it lacks one (platform_*_absent.c). */
extern const struct sgi_plat_ops *const sgi_plat_osmesa;
extern const struct sgi_plat_ops *const sgi_plat_egl;

/* EGL devices (platform_egl.c): how many, and whether index i is a
 * software one (EGL_MESA_device_software); -1 when EGL has no device
 * enumeration.  Creates nothing. */
int sgi_plat_egl_devices(void);
int sgi_plat_egl_device_is_software(int i);
int sgi_plat_egl_surfaceless(void); /* the surfaceless platform is there */

/*
 * The platform a pipe of this configuration gets: SG_PLATFORM (the
 * environment, "osmesa", "egl", "egl-device[:N]" or "auto") over cfg's.
 * Refuses, creating nothing, a platform the build lacks or an unknown
 * device (SG_EGL), a malformed SG_PLATFORM (SG_EINVAL).  AUTO stays AUTO:
 * sgi_plat_create tries the candidates in order.
 */
sg_status sgi_plat_resolve(const sg_pipe_config *cfg, sg_platform *kind, int *device, const char *fn);

/* Creates, makes current and loads the GL table. */
sg_status sgi_plat_create(struct sgi_plat **out, sg_platform kind, int device, int width, int height,
                         unsigned char *buf);
void sgi_plat_make_current(struct sgi_plat *pl);
/* Releases (if current), destroys, frees.  Call with pl current, in its thread. */
void sgi_plat_destroy(struct sgi_plat *pl);
static inline void sgi_plat_read_image(struct sgi_plat *pl, unsigned char *rgba) { pl->ops->read_image(pl, rgba); }
static inline void sgi_plat_retarget(struct sgi_plat *pl, unsigned char *rgba) { pl->ops->retarget(pl, rgba); }

/* Contexts alive in the process, of every platform (tests: zero after
 * teardown), and EGL displays initialised by the library (one per EGL
 * platform and device used, kept for the process: platform_egl.c). */
int sgi_plat_contexts_alive(void);
int sgi_plat_egl_displays_alive(void);
/* GL names found alive (glIs*) after a pipe deleted everything: zero
 * unless something leaks (tests). */
int sgi_plat_names_left(void);
/* Counters, kept by platform.c, platform_*.c and the pipe's teardown. */
void sgi_plat_count(int delta);
void sgi_plat_note_names_left(int n);

#endif
