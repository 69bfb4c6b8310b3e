/*
 * window.h — the viewer's window: an X11 window that shows the frames
 * the pipes (or the wall) render, and hands back the user's input.
 *
 * Why the window shows a read-back image instead of owning a GL context: a
 * frame in sgview is one sg_image — one pipe's, or a wall's tiles composed
 * by several pipes on any platform (OSMesa, EGL surfaceless, EGL device) —
 * so presenting that image is the one path that shows every configuration
 * the viewer can render, and it keeps GL out of the window code.  The cost
 * is one XPutImage per frame (about 2 ms at 800x600 here, into a pixmap
 * that one XCopyArea puts on the window with its text), small beside a
 * llvmpipe frame.
 *
 * Threads: one thread owns a window (the viewer's main thread).
 */
#ifndef SGV_WINDOW_H
#define SGV_WINDOW_H

#include "sg/image.h"

typedef struct sgv_window sgv_window;

typedef enum sgv_event_kind {
	SGV_EV_NONE = 0,
	SGV_EV_KEY,    /* key: an ASCII character, or one of SGV_KEY_* */
	SGV_EV_DRAG,   /* dx, dy: pixels moved with button 1 held (orbit) */
	SGV_EV_ZOOM,   /* dz: +1 wheel up / button 3 drag up, -1 down */
	SGV_EV_RESIZE, /* w, h: the window's new size */
	SGV_EV_CLOSE,  /* the window manager asked the window to close */
} sgv_event_kind;

enum { SGV_KEY_ESCAPE = 27 };

typedef struct sgv_event {
	sgv_event_kind kind;
	int key;
	int dx, dy, dz;
	int w, h;
} sgv_event;

/* Opens a w x h window titled `title` on $DISPLAY.  Returns NULL (with a
 * message on stderr) when there is no display or X fails. */
sgv_window *sgv_window_open(int w, int h, const char *title);

/* Shows `img` (scaled 1:1, top-left) with `overlay` text lines (NULL or
 * empty: none) drawn over it, one per line, in the top-left corner. */
int sgv_window_show(sgv_window *win, const sg_image *img, const char *overlay);

/* Takes the next pending event without waiting; SGV_EV_NONE when none. */
sgv_event sgv_window_poll(sgv_window *win);

void sgv_window_close(sgv_window *win);

#endif
