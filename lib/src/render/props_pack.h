/*
 * props_pack.h — a node's render properties as the view stage copies them
 * into a draw list.  The format is the renderer's (its size is set by
 * draw-list entries, render.h); the core interns packings, one block per
 * distinct one, which node versions point to (props_intern.h), filled by
 * sg_node_set_props.  This header and props_pack.c depend on nothing but
 * the public sg_props, so the core's one arrow into the renderer ends here.
 */
#ifndef SGI_PROPS_PACK_H
#define SGI_PROPS_PACK_H

#include <stdint.h>

#include "sg/params.h"

/* The set mask, then the values of the fields set, in sg_props order
 * (four colours of 16 bytes, then six 4-byte scalars): 92 bytes when every
 * field is set.  Draw lists refer to an interned packing by address
 * (render/dlist.h, props_intern.h). */
#define SGI_PROPS_PACKED_BYTES 92
struct sgi_props_packed {
	uint32_t set;
	unsigned char v[SGI_PROPS_PACKED_BYTES - 4];
};
/* The bytes a packing with set mask `set` takes, the mask's 4 included
 * (bits past SG_PROP_ALL take none: pack and unpack ignore them). */
static inline uint32_t sgi_props_packed_len(uint32_t set)
{
	return 4 + 16 * (uint32_t)__builtin_popcount(set & 0xfu) + 4 * (uint32_t)__builtin_popcount(set & 0x3f0u);
}
/* Packs pr into its sgi_props_packed_len(pr->set) bytes at dst, which
 * need be no longer; returns that length.  Nothing past it is written. */
uint32_t sgi_props_pack(struct sgi_props_packed *dst, const sg_props *pr);
/* out = base with the fields packed at src over it (src: a packing's
 * bytes, wherever they were copied to); returns the bytes read. */
uint32_t sgi_props_unpack(sg_props *out, const sg_props *base, const unsigned char *src);

#endif
