# Baseline backend: pthreads only.
set(SG_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/variants/mutex/sync_mutex.c)
set(SG_BACKEND_LIBS "")
