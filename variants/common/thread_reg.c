/*
 * thread_reg.c — lazy per-thread registration, shared
 * by the rcu and epoch backends (see thread_reg.h).
 */
#include <pthread.h>
#include <stdlib.h>

#include "fatal.h"
#include "thread_reg.h"

static pthread_key_t reg_key;
static pthread_once_t reg_once = PTHREAD_ONCE_INIT;

/* Thread exit: glibc has already set the key to NULL before calling us. */
static void reg_exit(void *token)
{
	if (token)
		sgi_backend_thread_unregister(token);
}

static void reg_init(void)
{
	/* Without the key no thread could ever be unregistered; the
	 * library's reader sections cannot fail, so stop here. */
	if (pthread_key_create(&reg_key, reg_exit) != 0)
		sgi_fatal("pthread_key_create failed (thread registration)");
}

void *sgi_thread_reg_self(void)
{
	void *token;
	pthread_once(&reg_once, reg_init);
	token = pthread_getspecific(reg_key);
	if (token)
		return token;
	token = sgi_backend_thread_register();
	/* A non-NULL value is also what makes the destructor run at exit. */
	pthread_setspecific(reg_key, token);
	return token;
}

void sgi_thread_reg_offline(void)
{
	void *token;
	pthread_once(&reg_once, reg_init);
	token = pthread_getspecific(reg_key);
	if (!token)
		return;
	pthread_setspecific(reg_key, NULL);
	sgi_backend_thread_unregister(token);
}
