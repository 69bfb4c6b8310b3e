/*
 * gl_fns.h — the GL entry points the renderer calls, as a table per pipe.
 *
 * Each pipe fills its table through its platform's get-proc-address
 * (platform.h) instead of calling gl* symbols resolved at link time: with a
 * vendor's EGL (a GPU) the linked symbols would reach Mesa's dispatch, not
 * the vendor's context, and with OSMesa and glvnd's libOpenGL in one
 * process the link order decides which library answers (shared notes on
 * EGL).  A call through the table costs what a call through the PLT does
 * (docs/renderer.md has the measurement).
 */
#ifndef SGI_GL_FNS_H
#define SGI_GL_FNS_H

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <stddef.h>

/* X(name): the entry point gl<name>.  Kept sorted. */
#define SGI_GL_FUNCS(X)                                                                          \
	X(BindBuffer) X(BindFramebuffer) X(BindRenderbuffer) X(BindTexture) X(BlendFuncSeparate)  \
	X(BufferData) X(CallList) X(CheckFramebufferStatus) X(Clear) X(ClearColor) X(ClearDepth)  \
	X(ClipPlane) X(Color3ub) X(Color3ubv) X(Color4fv) X(ColorMask) X(ColorMaterial)          \
	X(ColorPointer) X(DeleteBuffers) X(DeleteFramebuffers) X(DeleteLists)                     \
	X(DeleteRenderbuffers) X(DeleteTextures) X(DepthFunc) X(DepthMask) X(Disable)             \
	X(DisableClientState) X(DrawArrays) X(DrawElements) X(Enable) X(EnableClientState)        \
	X(EndList) X(Finish) X(Fogf) X(Fogfv) X(Fogi) X(FramebufferRenderbuffer) X(Frustum)       \
	X(GenBuffers) X(GenFramebuffers) X(GenLists) X(GenRenderbuffers) X(GenTextures)           \
	X(GenerateMipmap) X(GetError) X(GetString) X(IsBuffer) X(IsFramebuffer) X(IsList)         \
	X(IsRenderbuffer) X(IsTexture) X(LightModeli) X(Lightf) X(Lightfv) X(LineWidth)           \
	X(LoadIdentity) X(LoadMatrixf) X(Materialf) X(Materialfv) X(MatrixMode) X(NewList)        \
	X(NormalPointer) X(PixelStorei) X(PointSize) X(PopMatrix) X(PushMatrix) X(ReadPixels)     \
	X(RenderbufferStorage) X(ShadeModel) X(TexCoordPointer) X(TexEnvi) X(TexImage2D)          \
	X(TexParameteri) X(Translated) X(Translatef) X(VertexPointer) X(Viewport)

struct sgi_gl {
#define SGI_GL_FIELD(n) __typeof__(&gl##n) n;
	SGI_GL_FUNCS(SGI_GL_FIELD)
#undef SGI_GL_FIELD
};

/* Fills t through get ("glClear" -> address); NULL when every entry point
 * was found, else the name of the first one missing. */
static inline const char *sgi_gl_load(struct sgi_gl *t, void *(*get)(const char *name))
{
#define SGI_GL_LOAD(n)                                             \
	if (!(t->n = (__typeof__(t->n))get("gl" #n)))            \
		return "gl" #n;
	SGI_GL_FUNCS(SGI_GL_LOAD)
#undef SGI_GL_LOAD
	return NULL;
}

#endif
