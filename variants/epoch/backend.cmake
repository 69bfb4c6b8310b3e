# Epoch backend: ConcurrencyKit's ck_epoch, grace periods polled with sleeps
# (see sync_epoch.c and docs/epoch.md for why).
# SG_BACKEND_PKG: PREFIX=pkg-config module pairs (cmake/sg_library.cmake).
set(SG_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/variants/epoch/sync_epoch.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/thread_reg.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/writer_mutex.c)
set(SG_BACKEND_PKG CK=ck)
