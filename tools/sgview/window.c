/*
 * window.c — Xlib window for sgview (see window.h).
 *
 * Plain Xlib on purpose: the only things the window does are put an image,
 * draw a few lines of text and report keys and the mouse, which Xlib does
 * with the server's built-in "fixed" font and no further dependency.
 */
#include "window.h"

#include <X11/Xlib.h>
#include <X11/Xutil.h>
#include <X11/keysym.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct sgv_window {
	Display *dpy;
	Window win;
	GC gc;
	Atom wm_delete;
	XImage *ximg;   /* BGRX copy of the last image, reused while its size holds */
	Pixmap back;    /* the frame and its text, copied to the window in one request */
	int w, h;
	int drag_button; /* button held (1 orbit, 3 zoom), 0 none */
	int last_x, last_y;
};

sgv_window *sgv_window_open(int w, int h, const char *title)
{
	sgv_window *win = calloc(1, sizeof *win);
	if (!win)
		return NULL;
	win->dpy = XOpenDisplay(NULL);
	if (!win->dpy) {
		fprintf(stderr, "sgview: cannot open the X display '%s'\n",
			getenv("DISPLAY") ? getenv("DISPLAY") : "(DISPLAY unset)");
		free(win);
		return NULL;
	}
	int scr = DefaultScreen(win->dpy);
	if (DefaultDepth(win->dpy, scr) < 24) {
		fprintf(stderr, "sgview: the X screen has depth %d; the window needs 24 or 32\n",
			DefaultDepth(win->dpy, scr));
		XCloseDisplay(win->dpy);
		free(win);
		return NULL;
	}
	win->win = XCreateSimpleWindow(win->dpy, RootWindow(win->dpy, scr), 0, 0, (unsigned)w,
				       (unsigned)h, 0, BlackPixel(win->dpy, scr),
				       BlackPixel(win->dpy, scr));
	XStoreName(win->dpy, win->win, title);
	XSelectInput(win->dpy, win->win,
		     ExposureMask | KeyPressMask | ButtonPressMask | ButtonReleaseMask |
			     PointerMotionMask | StructureNotifyMask);
	win->wm_delete = XInternAtom(win->dpy, "WM_DELETE_WINDOW", False);
	XSetWMProtocols(win->dpy, win->win, &win->wm_delete, 1);
	win->gc = XCreateGC(win->dpy, win->win, 0, NULL);
	XSetForeground(win->dpy, win->gc, WhitePixel(win->dpy, scr));
	XMapWindow(win->dpy, win->win);
	XSync(win->dpy, False);
	win->w = w;
	win->h = h;
	return win;
}

/* The XImage is ours (XDestroyImage would free its data with free()). */
static int ensure_ximage(sgv_window *win, int w, int h)
{
	if (win->ximg && win->ximg->width == w && win->ximg->height == h)
		return 0;
	if (win->ximg)
		XDestroyImage(win->ximg);
	if (win->back)
		XFreePixmap(win->dpy, win->back);
	win->ximg = NULL;
	win->back = 0;
	char *data = malloc((size_t)w * (size_t)h * 4);
	if (!data)
		return -1;
	int scr = DefaultScreen(win->dpy);
	win->ximg = XCreateImage(win->dpy, DefaultVisual(win->dpy, scr),
				 (unsigned)DefaultDepth(win->dpy, scr), ZPixmap, 0, data,
				 (unsigned)w, (unsigned)h, 32, 0);
	if (!win->ximg) {
		free(data);
		return -1;
	}
	win->back = XCreatePixmap(win->dpy, win->win, (unsigned)w, (unsigned)h,
				  (unsigned)DefaultDepth(win->dpy, scr));
	return 0;
}

int sgv_window_show(sgv_window *win, const sg_image *img, const char *overlay)
{
	if (!img || !img->rgba || ensure_ximage(win, img->width, img->height) != 0)
		return -1;
	XImage *x = win->ximg;
	/* A TrueColor visual's masks say where each 8-bit channel goes. */
	int rs = __builtin_ctzl(x->red_mask), gs = __builtin_ctzl(x->green_mask),
	    bs = __builtin_ctzl(x->blue_mask);
	for (int y = 0; y < img->height; y++) {
		const unsigned char *s = img->rgba + (size_t)y * (size_t)img->width * 4;
		for (int i = 0; i < img->width; i++, s += 4)
			XPutPixel(x, i, y,
				  (unsigned long)s[0] << rs | (unsigned long)s[1] << gs |
					  (unsigned long)s[2] << bs);
	}
	/* Image and text go to the pixmap, then to the window in one copy:
	 * drawn on the window one after the other, anyone reading it between
	 * the two (a screenshot, a compositor) got the frame without its text. */
	XPutImage(win->dpy, win->back, win->gc, x, 0, 0, 0, 0, (unsigned)img->width,
		  (unsigned)img->height);
	if (overlay) {
		int line = 0;
		for (const char *p = overlay; *p;) {
			const char *e = strchr(p, '\n');
			int n = e ? (int)(e - p) : (int)strlen(p);
			XDrawString(win->dpy, win->back, win->gc, 6, 14 + 14 * line++, p, n);
			p += n + (e != NULL);
		}
	}
	XCopyArea(win->dpy, win->back, win->win, win->gc, 0, 0, (unsigned)img->width,
		  (unsigned)img->height, 0, 0);
	XFlush(win->dpy);
	return 0;
}

sgv_event sgv_window_poll(sgv_window *win)
{
	sgv_event ev = {0};
	while (XPending(win->dpy)) {
		XEvent xe;
		XNextEvent(win->dpy, &xe);
		switch (xe.type) {
		case KeyPress: {
			char buf[8];
			KeySym ks;
			int n = XLookupString(&xe.xkey, buf, sizeof buf, &ks, NULL);
			if (ks == XK_Escape) {
				ev.kind = SGV_EV_KEY;
				ev.key = SGV_KEY_ESCAPE;
				return ev;
			}
			if (n == 1) {
				ev.kind = SGV_EV_KEY;
				ev.key = (unsigned char)buf[0];
				return ev;
			}
			break;
		}
		case ButtonPress:
			if (xe.xbutton.button == Button4 || xe.xbutton.button == Button5) {
				ev.kind = SGV_EV_ZOOM;
				ev.dz = xe.xbutton.button == Button4 ? 1 : -1;
				return ev;
			}
			win->drag_button = (int)xe.xbutton.button;
			win->last_x = xe.xbutton.x;
			win->last_y = xe.xbutton.y;
			break;
		case ButtonRelease:
			win->drag_button = 0;
			break;
		case MotionNotify: {
			if (!win->drag_button)
				break;
			/* Take the latest position only: a fast drag queues many. */
			while (XCheckTypedWindowEvent(win->dpy, win->win, MotionNotify, &xe))
				;
			int dx = xe.xmotion.x - win->last_x, dy = xe.xmotion.y - win->last_y;
			win->last_x = xe.xmotion.x;
			win->last_y = xe.xmotion.y;
			if (win->drag_button == 1) {
				ev.kind = SGV_EV_DRAG;
				ev.dx = dx;
				ev.dy = dy;
				return ev;
			}
			if (win->drag_button == 3 && dy) {
				ev.kind = SGV_EV_ZOOM;
				ev.dz = dy < 0 ? 1 : -1;
				return ev;
			}
			break;
		}
		case ConfigureNotify:
			if (xe.xconfigure.width != win->w || xe.xconfigure.height != win->h) {
				win->w = xe.xconfigure.width;
				win->h = xe.xconfigure.height;
				ev.kind = SGV_EV_RESIZE;
				ev.w = win->w;
				ev.h = win->h;
				return ev;
			}
			break;
		case ClientMessage:
			if ((Atom)xe.xclient.data.l[0] == win->wm_delete) {
				ev.kind = SGV_EV_CLOSE;
				return ev;
			}
			break;
		default:
			break;
		}
	}
	return ev;
}

void sgv_window_close(sgv_window *win)
{
	if (!win)
		return;
	if (win->ximg)
		XDestroyImage(win->ximg);
	if (win->back)
		XFreePixmap(win->dpy, win->back);
	XFreeGC(win->dpy, win->gc);
	XDestroyWindow(win->dpy, win->win);
	XCloseDisplay(win->dpy);
	free(win);
}
