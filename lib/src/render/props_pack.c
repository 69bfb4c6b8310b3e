/*
 * props_pack.c — packing and unpacking of render properties (the format:
 * props_pack.h).
 */
#include <stddef.h>
#include <string.h>

#include "props_pack.h"

/* sg_props' fields in packing order: four colours, then six scalars. */
static const uint16_t prop_off[] = {
	offsetof(sg_props, ambient),    offsetof(sg_props, diffuse),    offsetof(sg_props, specular),
	offsetof(sg_props, emission),   offsetof(sg_props, shininess),  offsetof(sg_props, opacity),
	offsetof(sg_props, line_width), offsetof(sg_props, point_size), offsetof(sg_props, shading),
	offsetof(sg_props, lighting),
};
#define NCOLOUR 4
#define NFIELD 10
_Static_assert(SG_PROP_ALL == (1u << NFIELD) - 1, "every property has its place in the packing");
_Static_assert(sizeof(sg_shading) == 4 && sizeof(int) == 4 && sizeof(float) == 4, "4-byte scalars");
_Static_assert(4 + NCOLOUR * 16 + (NFIELD - NCOLOUR) * 4 == SGI_PROPS_PACKED_BYTES, "room for every field, and no more");
_Static_assert(SG_PROP_AMBIENT == 1 && SG_PROP_EMISSION == 8 && SG_PROP_LIGHTING == 0x200,
               "sgi_props_packed_len's masks: colours in bits 0-3, scalars in 4-9");

uint32_t sgi_props_pack(struct sgi_props_packed *dst, const sg_props *pr)
{
	unsigned char *o = dst->v;
	int i;
	dst->set = pr->set;
	/* Constant sizes, so that each copy is a move, not a call. */
	for (i = 0; i < NCOLOUR; i++)
		if (pr->set & (1u << i)) {
			memcpy(o, (const char *)pr + prop_off[i], 16);
			o += 16;
		}
	for (; i < NFIELD; i++)
		if (pr->set & (1u << i)) {
			memcpy(o, (const char *)pr + prop_off[i], 4);
			o += 4;
		}
	return (uint32_t)(4 + (o - dst->v));
}

uint32_t sgi_props_unpack(sg_props *out, const sg_props *base, const unsigned char *src)
{
	const unsigned char *in = src + 4;
	uint32_t set;
	int i;
	memcpy(&set, src, sizeof set);
	*out = *base;
	for (i = 0; i < NCOLOUR; i++)
		if (set & (1u << i)) {
			memcpy((char *)out + prop_off[i], in, 16);
			in += 16;
		}
	if (set >> NCOLOUR)
		for (; i < NFIELD; i++)
			if (set & (1u << i)) {
				memcpy((char *)out + prop_off[i], in, 4);
				in += 4;
			}
	return (uint32_t)(in - src);
}

