/*
 * cache_key.h — context cache keys (paper 4.3): one concept, one place.
 *
 * A pipe keeps GL objects made from a primitive's arrays or a texture's
 * texels (its context cache) and must know when they no longer describe
 * the object.  The manager gives each object a key when it is created and
 * a new one whenever the data such an object is made from changes:
 *
 *   fields      struct sgi_prim_ver's `key` (its arrays), struct
 *               sgi_tex_ver's `key_id` (its GL name: a new one on create)
 *               and `key_data` (texels and parameters), in internal.h.
 *               They live in the immutable version with the data they
 *               describe, so a pipe that reads a version reads the key
 *               that matches it: the paper's "do not compare keys while a
 *               writer changes the object" needs no policy.
 *   generation  sgi_cache_key_next(), here: unique for the life of the
 *               process (across scenes: a pipe may move between them) and
 *               increasing.
 *   assignment  sgi_cache_key_assign(), called by commit() (txn.c) for each
 *               version it publishes, after the transaction's calls: one
 *               key per object per transaction, however many calls
 *               changed it.
 *   comparison  sgi_cache_key_matches(), for the render stage.
 */
#ifndef SGI_CACHE_KEY_H
#define SGI_CACHE_KEY_H

#include <stdint.h>

/* 0 is no key: an empty cache entry never matches. */
typedef uint64_t sgi_cache_key;

sgi_cache_key sgi_cache_key_next(void);

/* Gives v (a version of `kind` about to be published, not a tombstone)
 * the keys that its change bits (SGI_CH_DATA, SGI_CH_TEXID) call for. */
struct sgi_ver;
void sgi_cache_key_assign(int kind, struct sgi_ver *v, uint32_t flags);

/* A cache entry made for (key, gen) still describes the version with
 * (vkey, vgen): the same key of the same object.  Keys alone are unique,
 * so the generation only guards an entry against a slot's next tenant if
 * keys were ever reused; the render stage has always compared both. */
static inline int sgi_cache_key_matches(sgi_cache_key key, uint32_t gen, sgi_cache_key vkey, uint32_t vgen)
{
	return key && key == vkey && gen == vgen;
}

#endif
