# Baseline backend: pthreads only.
# SG_BACKEND_PKG: PREFIX=pkg-config module pairs (cmake/sg_library.cmake).
set(SG_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/variants/mutex/sync_mutex.c)
set(SG_BACKEND_PKG "")
