/*
 * tsan.h — happens-before annotations for ThreadSanitizer.
 *
 * Only for edges that really exist but that TSan cannot see because they
 * are made inside uninstrumented libraries (liburcu's and ck's grace
 * periods).  They compile to nothing outside TSan builds.  Never use them
 * to quiet a report about the project's own data.
 */
#ifndef SG_TSAN_H
#define SG_TSAN_H

#if defined(__SANITIZE_THREAD__)
#define SG_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SG_TSAN 1
#endif
#endif

#ifdef SG_TSAN
void __tsan_acquire(void *addr);
void __tsan_release(void *addr);
#define sg_tsan_acquire(p) __tsan_acquire((void *)(p))
#define sg_tsan_release(p) __tsan_release((void *)(p))
#else
#define sg_tsan_acquire(p) ((void)(p))
#define sg_tsan_release(p) ((void)(p))
#endif

#endif
