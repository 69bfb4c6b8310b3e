/*
 * platform_egl_absent.c — a build without EGL (libegl-dev not found):
 * asking for it answers SG_EGL, and the automatic choice is OSMesa.
 */
#include "platform.h"

const struct sgi_plat_ops *const sgi_plat_egl = NULL;
int sgi_plat_egl_devices(void) { return -1; }
int sgi_plat_egl_device_is_software(int i) { return (void)i, 0; }
int sgi_plat_egl_surfaceless(void) { return 0; }
int sgi_plat_egl_displays_alive(void) { return 0; }
