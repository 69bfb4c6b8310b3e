# Baseline backend: pthreads only.
# SG_BACKEND_PKG: PREFIX=pkg-config module pairs (cmake/sg_library.cmake).
set(SG_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/variants/mutex/sync_mutex.c)
set(SG_BACKEND_PKG "")
# What it promises, for the tests that apply to one kind of backend
# (tests/CMakeLists.txt): none of the caps; writers wait for readers.
set(SG_BACKEND_CAPS "")
