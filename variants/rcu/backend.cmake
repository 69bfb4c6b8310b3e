# RCU backend: liburcu, memb flavour (see sync_rcu.c for why).
# SG_BACKEND_PKG: PREFIX=pkg-config module pairs (cmake/sg_library.cmake).
set(SG_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/variants/rcu/sync_rcu.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/thread_reg.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/writer_mutex.c)
set(SG_BACKEND_PKG URCU=liburcu)
