/*
 * platform_osmesa_absent.c — a build without OSMesa (-DSG_OSMESA=OFF, or
 * a Mesa that no longer ships it): asking for it answers SG_EGL.
 */
#include "platform.h"

const struct sgi_plat_ops *const sgi_plat_osmesa = NULL;
