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
#ifndef SG_KIND_H
#define SG_KIND_H

#include <stddef.h>

#include "internal.h"

enum sg_ref_type {
	SG_REF_IDS,       /* struct sg_ids * */
	SG_REF_IDS_BOXED, /* struct sg_ids *, a children list: sums boxes */
	SG_REF_BLOB,      /* struct sg_blob * */
	SG_REF_PARAMS,    /* struct sg_params * */
	SG_REF_NODE_EXT,  /* struct sg_node_ext *: a change set carries its
	                     fields but the callbacks, which stay the replica's */
};

struct sg_ref_field { uint16_t off; uint8_t type; };
struct sg_plain_field { uint16_t off, size; };

#define SG_KIND_REFS_MAX (SG_ATTR_COUNT + 1)
#define SG_KIND_LOCAL_MAX 8
#define SG_KIND_DIGEST_MAX 20

struct sg_kind_desc {
	const char *name;                 /* in messages */
	size_t size;                      /* bytes of the version struct */
	void (*init)(struct sg_ver *v);   /* defaults after zeroing; NULL: none */
	uint8_t nrefs, nlocal, ndigest;
	struct sg_ref_field refs[SG_KIND_REFS_MAX];
	uint16_t local[SG_KIND_LOCAL_MAX]; /* offsets of pointer-sized fields */
	struct sg_plain_field digest[SG_KIND_DIGEST_MAX];
};

extern const struct sg_kind_desc sg_kinds[SG_K_COUNT];
/* The fields of a node's out-of-line block (SG_REF_NODE_EXT): local and
 * digest as above; size, the bytes a change set carries. */
extern const struct sg_kind_desc sg_node_ext_desc;

/* The reference field f of version v. */
static inline void **sg_ref_at(struct sg_ver *v, const struct sg_ref_field *f)
{
	return (void **)((char *)v + f->off);
}
static inline void *sg_ref_get(const struct sg_ver *v, const struct sg_ref_field *f)
{
	return *(void *const *)((const char *)v + f->off);
}

/* Takes / drops one reference on p (NULL is accepted), by type (ver.c). */
void sg_ref_take(int type, void *p);
void sg_ref_drop(int type, void *p);

#endif
