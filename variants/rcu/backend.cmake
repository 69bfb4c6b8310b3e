# RCU backend: liburcu, memb flavour (see sync_rcu.c for why).
# SG_BACKEND_PKG: PREFIX=pkg-config module pairs (cmake/sg_library.cmake).
set(SG_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/variants/rcu/sync_rcu.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/thread_reg.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/writer_mutex.c)
set(SG_BACKEND_PKG URCU=liburcu)
# What it promises, for the tests that apply to one kind of backend
# (tests/CMakeLists.txt makes each an SGT_CAP_<NAME> definition):
# writers_overlap_readers: a writer never waits for a reader section.
set(SG_BACKEND_CAPS writers_overlap_readers)
