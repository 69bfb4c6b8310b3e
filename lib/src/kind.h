/*
 * kind.h — one descriptor per object kind (node, primitive, texture).
 *
 * What the core does to a version without knowing its kind — create it
 * with defaults, clone it copy-on-write, free it (ver.c), send it to a
 * replica, rebuild it there and digest it (repl.c) — is driven by its
 * kind's descriptor: the struct's size, and where its fields of each sort
 * lie.  A new field of a version struct is one line here, and every one
 * of those operations treats it alike.
 *
 *   refs    counted references (id lists, blobs, the parameter block, a
 *           node's out-of-line block):
 *           a clone takes one on each, a free drops each, a change set
 *           sends each as a reference code (repl.c) in this order.
 *   local   this process's pointers: a change set never carries them, a
 *           replica keeps its own.  (A node's callbacks are such fields
 *           of its out-of-line block, kept by that ref type's decoding.)
 *   digest  the plain fields replicas must agree on (with gen and every
 *           ref); derived and per-process ones — sealed fields, cache keys
 *           — are left out.
 */
#ifndef SGI_KIND_H
#define SGI_KIND_H

#include <stddef.h>

#include "internal.h"

enum sgi_ref_type {
	SGI_REF_IDS,       /* struct sgi_ids * */
	SGI_REF_IDS_BOXED, /* struct sgi_ids *, a children list: sums boxes */
	SGI_REF_BLOB,      /* struct sgi_blob * */
	SGI_REF_PARAMS,    /* struct sgi_params * */
	SGI_REF_NODE_EXT,  /* struct sgi_node_ext *: a change set carries its
	                     fields but the callbacks, which stay the replica's */
	SGI_REF_PROPS,     /* struct sgi_props_blk *, interned (props_intern.h):
	                     a change set carries the packing */
};

struct sgi_ref_field { uint16_t off; uint8_t type; };
struct sgi_plain_field { uint16_t off, size; };

#define SGI_KIND_REFS_MAX (SG_ATTR_COUNT + 1)
#define SGI_KIND_LOCAL_MAX 8
#define SGI_KIND_DIGEST_MAX 20

struct sgi_kind_desc {
	const char *name;                 /* in messages */
	size_t size;                      /* bytes of the version struct, and
	                                     what a change set carries */
	void (*init)(struct sgi_ver *v);   /* defaults after zeroing; NULL: none */
	uint8_t nrefs, nlocal, ndigest;
	struct sgi_ref_field refs[SGI_KIND_REFS_MAX];
	uint16_t local[SGI_KIND_LOCAL_MAX]; /* offsets of pointer-sized fields */
	struct sgi_plain_field digest[SGI_KIND_DIGEST_MAX];
};

extern const struct sgi_kind_desc sgi_kinds[SGI_K_COUNT];
/* The fields of a node's out-of-line block (SGI_REF_NODE_EXT): local and
 * digest as above; size, the bytes a change set carries. */
extern const struct sgi_kind_desc sgi_node_ext_desc;

/* The reference field f of version v. */
static inline void **sgi_ref_at(struct sgi_ver *v, const struct sgi_ref_field *f)
{
	return (void **)((char *)v + f->off);
}
static inline void *sgi_ref_get(const struct sgi_ver *v, const struct sgi_ref_field *f)
{
	return *(void *const *)((const char *)v + f->off);
}

/* Takes / drops one reference on p (NULL is accepted), by type (ver.c). */
void sgi_ref_take(int type, void *p);
void sgi_ref_drop(int type, void *p);

#endif
