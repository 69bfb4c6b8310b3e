/**
 * @file
 * sg/status.h — status codes returned by every call of the library.
 *
 * Every public call that can fail returns an sg_status.  A call that
 * returns anything but SG_OK has changed nothing (SQLite's rule): the
 * graph, the pools and the caller's out-parameters are as they were.  The
 * one exception is SG_EOWNERDEAD, a lock granted (sg/lock.h).
 * sg_strerror() gives the fixed
 * meaning of a code; sg_errmsg() gives the calling thread's last detailed
 * message ("sg_node_add_child: child is an ancestor of parent").
 *
 * Threads: both calls may be made from any thread at any time, inside
 * transactions and reader sections too, and never wait.
 */
#ifndef SG_STATUS_H
#define SG_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

/** What a call answers.  SG_OK is 0, so `if (st)` tests for failure. */
typedef enum sg_status {
	SG_OK = 0,   /**< success */
	SG_EINVAL,   /**< bad argument: NULL pointer, out-of-range enum or size */
	SG_ESTALE,   /**< handle is null, made up, or its object was destroyed */
	SG_ENOMEM,   /**< an allocation failed */
	SG_ECYCLE,   /**< the change would make the graph cyclic */
	SG_EFULL,    /**< a pool is at its capacity and may not grow */
	SG_EBUSY,    /**< the object is locked by another thread, or in use */
	SG_EEXIST,   /**< the relation already exists (child already added) */
	SG_ENOENT,   /**< the relation or the thing asked for does not exist (child not
	                 present, no image yet, no camera on the node) */
	SG_ESTATE,   /**< call not valid now: no transaction open, inside a reader
	                 section, a frame begun and not waited for */
	SG_ETHREAD,  /**< call made from a thread that does not own the object */
	SG_EIO,      /**< reading or writing a file failed, or it is malformed */
	SG_EGL,      /**< the GL platform (OSMesa, EGL) failed, or lacks what was asked for */
	SG_ETIMEDOUT,/**< a bounded wait ran out */
	SG_EREMOTE,  /**< another rank failed, or a change set did not apply (sg/cluster.h) */
	/** The lock is granted, but its previous owner's thread ended while
	 *  holding it (as EOWNERDEAD of a robust mutex): what that thread did
	 *  under the lock may be half done.  The caller holds the lock now and
	 *  unlocks it as usual.  The one status other than SG_OK after which a
	 *  call has changed something: the lock's owner (sg/lock.h). */
	SG_EOWNERDEAD,
	SG_STATUS_COUNT /**< the number of codes; not a code */
} sg_status;

/** Fixed English text for a code; never NULL, also for unknown codes. */
const char *sg_strerror(int status);

/**
 * The calling thread's last detailed error message, set by the last call
 * of this thread that failed.  Valid until this thread's next failing call.
 * Never NULL ("" when nothing has failed yet).
 */
const char *sg_errmsg(void);

#ifdef __cplusplus
}
#endif
#endif
