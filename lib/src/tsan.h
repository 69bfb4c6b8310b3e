/*
 * tsan.h — happens-before annotations for ThreadSanitizer.
 *
 * Only for edges that really exist but that TSan cannot see because they
 * are made inside uninstrumented libraries (liburcu's and ck's grace
 * periods).  They compile to nothing outside TSan builds.  Never use them
 * to quiet a report about the project's own data.
 */
#ifndef SGI_TSAN_H
#define SGI_TSAN_H

#if defined(__SANITIZE_THREAD__)
#define SGI_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SGI_TSAN 1
#endif
#endif

#ifdef SGI_TSAN
void __tsan_acquire(void *addr);
void __tsan_release(void *addr);
#define sgi_tsan_acquire(p) __tsan_acquire((void *)(p))
#define sgi_tsan_release(p) __tsan_release((void *)(p))
#else
#define sgi_tsan_acquire(p) ((void)(p))
#define sgi_tsan_release(p) ((void)(p))
#endif

#endif
