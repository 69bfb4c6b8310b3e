/*
 * changeset.h — the format of a change set (repl.h says what one is):
 * written by cs_encode.c below the transactions, read by repl.c above.
 *
 *   header   u32 magic, u32 committed, u32 records
 *   record   u8 kind, u8 created, u8 dead, u8 0, u32 idx, u32 gen, u32 flags,
 *            then, unless dead, the version's bytes (its struct's size)
 *            and its references
 *   ref      u8 code: 0 none, 1 the same as the slot's current version's,
 *            2 inline: u32 count, u32 elem, count*elem bytes (a blob), or
 *            the parameter block's bytes, or a node's props packing (its
 *            u32 set mask first, which gives its length: props_pack.h),
 *            3 an id list as its change from the current version's:
 *            u32 n, n u64 keys removed, u32 m, m (u32 id, u64 key) appended
 *
 * Versions travel as their struct's bytes: the ranks of one cluster run one
 * binary, so layouts agree; every pointer in them is replaced on arrival.
 * "The same as the current version's" is what keeps an edit small: a
 * colour change does not send the vertex arrays again.
 */
#ifndef SGI_CHANGESET_H
#define SGI_CHANGESET_H

#define SGI_CS_MAGIC 0x53474353u /* "SGCS" */

enum { REF_NONE = 0, REF_SAME = 1, REF_INLINE = 2, REF_DIFF = 3 };

#endif
