/*
 * platform_egl.c — EGL contexts with no window: the surfaceless platform
 * (EGL_MESA_platform_surfaceless) or a device (EGL_EXT_platform_device,
 * a GPU's or Mesa's software one).  A context has no default framebuffer:
 * the pipe draws into a framebuffer object of its tile's size (colour and
 * depth-stencil renderbuffers) and reads it back with glReadPixels, rows
 * flipped to top-down by GL_MESA_pack_invert where the driver has it.
 *
 * Displays are shared by the process's pipes, initialised with the first
 * context on them, under one mutex, and kept for the process: terminating
 * one unloads Mesa's driver, which then leaves what it allocated under an
 * unknown module (LeakSanitizer: tens of leaks no suppression can name),
 * and the next pipe would load the driver again.  Contexts are compatibility
 * profile (no attributes: the highest version with the fixed-function
 * pipeline, display lists and buffer objects).
 */
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "platform.h"

#define MAX_DEVICES 16

static pthread_mutex_t mtx = PTHREAD_MUTEX_INITIALIZER;
static int probed;
static int surfaceless;               /* the surfaceless platform is there */
static int ndev = -1;                 /* -1: no device enumeration */
static EGLDeviceEXT devs[MAX_DEVICES];
static int soft[MAX_DEVICES];
/* Displays: 0 surfaceless, 1 + i device i; initialised once, kept. */
static EGLDisplay disp[1 + MAX_DEVICES];
static int displays_alive;

struct egl {
	int slot;          /* in disp[] */
	EGLDisplay d;      /* disp[slot] */
	EGLContext ctx;
	GLuint fbo, rb[2]; /* colour, depth-stencil */
	int invert;        /* GL_MESA_pack_invert: rows come top-down */
	unsigned char *row;
};

static int has_word(const char *list, const char *w)
{
	size_t n = strlen(w);
	const char *s = list;
	while (s && (s = strstr(s, w))) {
		if ((s == list || s[-1] == ' ') && (s[n] == ' ' || !s[n]))
			return 1;
		s += n;
	}
	return 0;
}

/* Under mtx: what the client extensions offer, once per process. */
static void probe(void)
{
	const char *ext;
	if (probed)
		return;
	probed = 1;
	ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
	if (!ext)
		return;
	surfaceless = has_word(ext, "EGL_MESA_platform_surfaceless");
	if (has_word(ext, "EGL_EXT_platform_device") &&
	    (has_word(ext, "EGL_EXT_device_enumeration") || has_word(ext, "EGL_EXT_device_base"))) {
		PFNEGLQUERYDEVICESEXTPROC query = (PFNEGLQUERYDEVICESEXTPROC)eglGetProcAddress("eglQueryDevicesEXT");
		PFNEGLQUERYDEVICESTRINGEXTPROC str =
			(PFNEGLQUERYDEVICESTRINGEXTPROC)eglGetProcAddress("eglQueryDeviceStringEXT");
		EGLint n = 0, i;
		if (query && str && query(MAX_DEVICES, devs, &n)) {
			ndev = n;
			for (i = 0; i < n; i++) {
				const char *de = str(devs[i], EGL_EXTENSIONS);
				soft[i] = de && has_word(de, "EGL_MESA_device_software");
			}
		}
	}
}

int sgi_plat_egl_devices(void)
{
	int n;
	pthread_mutex_lock(&mtx);
	probe();
	n = ndev;
	pthread_mutex_unlock(&mtx);
	return n;
}

int sgi_plat_egl_device_is_software(int i)
{
	int s;
	pthread_mutex_lock(&mtx);
	probe();
	s = i >= 0 && i < ndev && soft[i];
	pthread_mutex_unlock(&mtx);
	return s;
}

int sgi_plat_egl_surfaceless(void)
{
	int s;
	pthread_mutex_lock(&mtx);
	probe();
	s = surfaceless;
	pthread_mutex_unlock(&mtx);
	return s;
}

int sgi_plat_egl_displays_alive(void)
{
	int n;
	pthread_mutex_lock(&mtx);
	n = displays_alive;
	pthread_mutex_unlock(&mtx);
	return n;
}

static EGLDisplay display_get(int slot)
{
	EGLDisplay d;
	pthread_mutex_lock(&mtx);
	probe();
	if (!(d = disp[slot])) {
		if (slot == 0 && surfaceless)
			d = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
		else if (slot > 0 && slot - 1 < ndev)
			d = eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devs[slot - 1], NULL);
		else
			d = EGL_NO_DISPLAY;
		if (d != EGL_NO_DISPLAY && !eglInitialize(d, NULL, NULL))
			d = EGL_NO_DISPLAY;
		if (d != EGL_NO_DISPLAY) {
			disp[slot] = d;
			displays_alive++;
		}
	}
	pthread_mutex_unlock(&mtx);
	return d;
}

static sg_status fbo_create(struct sgi_plat *pl, struct egl *e)
{
	const struct sgi_gl *gl = &pl->gl;
	const char *ext;
	gl->GenFramebuffers(1, &e->fbo);
	gl->BindFramebuffer(GL_FRAMEBUFFER, e->fbo);
	gl->GenRenderbuffers(2, e->rb);
	gl->BindRenderbuffer(GL_RENDERBUFFER, e->rb[0]);
	gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, pl->width, pl->height);
	gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, e->rb[0]);
	gl->BindRenderbuffer(GL_RENDERBUFFER, e->rb[1]);
	gl->RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, pl->width, pl->height);
	gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, e->rb[1]);
	gl->BindRenderbuffer(GL_RENDERBUFFER, 0);
	if (gl->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE || gl->GetError() != GL_NO_ERROR)
		return sgi_err(SG_EGL, "sg_pipe_create: a %dx%d framebuffer object is not complete", pl->width,
		              pl->height);
	ext = (const char *)gl->GetString(GL_EXTENSIONS);
	e->invert = ext && has_word(ext, "GL_MESA_pack_invert");
	if (e->invert)
		gl->PixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
	else if (!(e->row = sgi_malloc((size_t)pl->width * 4)))
		return sgi_err(SG_ENOMEM, "sg_pipe_create");
	return SG_OK;
}

static void fbo_delete(struct sgi_plat *pl, struct egl *e)
{
	const struct sgi_gl *gl = &pl->gl;
	gl->BindFramebuffer(GL_FRAMEBUFFER, 0);
	if (e->fbo)
		gl->DeleteFramebuffers(1, &e->fbo);
	gl->DeleteRenderbuffers(2, e->rb);
	/* Counted for the tests: nothing of ours is left in the context. */
	sgi_plat_note_names_left((e->fbo && gl->IsFramebuffer(e->fbo)) + (e->rb[0] && gl->IsRenderbuffer(e->rb[0])) +
	                   (e->rb[1] && gl->IsRenderbuffer(e->rb[1])));
}

static void egl_release(struct sgi_plat *pl)
{
	struct egl *e = pl->impl;
	eglMakeCurrent(e->d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

static void egl_destroy(struct sgi_plat *pl)
{
	struct egl *e = pl->impl;
	EGLDisplay d = e->d;
	if (d == EGL_NO_DISPLAY) {
		sgi_free(e);
		pl->impl = NULL;
		return;
	}
	if (e->ctx != EGL_NO_CONTEXT) {
		fbo_delete(pl, e);
		pl->gl.Finish();
		eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
		eglDestroyContext(d, e->ctx);
		/* The thread's EGL state (nothing is current in it now). */
		eglReleaseThread();
	}
	sgi_free(e->row);
	sgi_free(e);
	pl->impl = NULL;
}

static sg_status egl_create(struct sgi_plat *pl, int device, unsigned char *buf)
{
	struct egl *e = sgi_calloc(1, sizeof *e);
	EGLDisplay d;
	sg_status st;
	(void)buf;
	if (!e)
		return sgi_err(SG_ENOMEM, "sg_pipe_create");
	e->slot = pl->kind == SG_PLATFORM_EGL_DEVICE ? 1 + device : 0;
	e->ctx = EGL_NO_CONTEXT;
	if ((e->d = d = display_get(e->slot)) == EGL_NO_DISPLAY) {
		sgi_free(e);
		return sgi_err(SG_EGL, "sg_pipe_create: cannot initialise the EGL display (%s)",
		              pl->kind == SG_PLATFORM_EGL_DEVICE ? "device" : "surfaceless");
	}
	pl->impl = e;
	/* The bound API is per thread. */
	if (!eglBindAPI(EGL_OPENGL_API) ||
	    (e->ctx = eglCreateContext(d, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, NULL)) == EGL_NO_CONTEXT) {
		egl_destroy(pl);
		return sgi_err(SG_EGL, "sg_pipe_create: eglCreateContext failed (0x%x)", (unsigned)eglGetError());
	}
	if (!eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx)) {
		eglDestroyContext(d, e->ctx);
		e->ctx = EGL_NO_CONTEXT;
		egl_destroy(pl);
		return sgi_err(SG_EGL, "sg_pipe_create: eglMakeCurrent failed (0x%x)", (unsigned)eglGetError());
	}
	if ((st = fbo_create(pl, e))) {
		egl_destroy(pl);
		return st;
	}
	return SG_OK;
}

static void egl_make_current(struct sgi_plat *pl)
{
	struct egl *e = pl->impl;
	eglMakeCurrent(e->d, EGL_NO_SURFACE, EGL_NO_SURFACE, e->ctx);
}

static void egl_read_image(struct sgi_plat *pl, unsigned char *rgba)
{
	struct egl *e = pl->impl;
	size_t stride = (size_t)pl->width * 4;
	int y;
	pl->gl.ReadPixels(0, 0, pl->width, pl->height, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
	if (e->invert)
		return;
	for (y = 0; y < pl->height / 2; y++) {
		unsigned char *a = rgba + (size_t)y * stride, *b = rgba + (size_t)(pl->height - 1 - y) * stride;
		memcpy(e->row, a, stride);
		memcpy(a, b, stride);
		memcpy(b, e->row, stride);
	}
}

static void egl_retarget(struct sgi_plat *pl, unsigned char *rgba)
{
	(void)pl, (void)rgba; /* read_image copies out of the FBO */
}

static void *egl_get_proc(const char *name) { return (void *)eglGetProcAddress(name); }

static const struct sgi_plat_ops ops = {
	.name = "EGL",
	.create = egl_create,
	.make_current = egl_make_current,
	.release = egl_release,
	.destroy = egl_destroy,
	.read_image = egl_read_image,
	.retarget = egl_retarget,
	.get_proc = egl_get_proc,
};
const struct sgi_plat_ops *const sgi_plat_egl = &ops;
