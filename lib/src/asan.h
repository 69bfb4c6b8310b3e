/*
 * asan.h — AddressSanitizer's hooks for the library's own allocators
 * (recycle.c, slab.c).  They compile to nothing outside ASan builds.
 *
 * Poisoning: a block the library keeps for reuse is poisoned, so that a
 * use after free of it still reports as one.  Root regions: memory the
 * library maps itself is not heap to LeakSanitizer, which would then miss
 * the pointers kept there (a version's lists and blocks) and call what
 * they hold leaked; each chunk is registered as a region LSan scans.
 */
#ifndef SGI_ASAN_H
#define SGI_ASAN_H

#if defined(__SANITIZE_ADDRESS__)
#define SGI_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SGI_ASAN 1
#endif
#endif

#ifdef SGI_ASAN
#include <sanitizer/asan_interface.h>
#include <sanitizer/lsan_interface.h>
#define SGI_POISON(p, n) ASAN_POISON_MEMORY_REGION(p, n)
#define SGI_UNPOISON(p, n) ASAN_UNPOISON_MEMORY_REGION(p, n)
#define SGI_LSAN_ROOT(p, n) __lsan_register_root_region(p, n)
#define SGI_LSAN_UNROOT(p, n) __lsan_unregister_root_region(p, n)
#else
#define SGI_POISON(p, n) ((void)(p), (void)(n))
#define SGI_UNPOISON(p, n) ((void)(p), (void)(n))
#define SGI_LSAN_ROOT(p, n) ((void)(p), (void)(n))
#define SGI_LSAN_UNROOT(p, n) ((void)(p), (void)(n))
#endif

#endif
