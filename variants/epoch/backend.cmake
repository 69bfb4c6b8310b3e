# Epoch backend: ConcurrencyKit's ck_epoch, grace periods polled with sleeps
# (see sync_epoch.c and docs/epoch.md for why).
pkg_check_modules(CK REQUIRED IMPORTED_TARGET ck)
set(SG_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/variants/epoch/sync_epoch.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/thread_reg.c
                       ${CMAKE_CURRENT_SOURCE_DIR}/variants/common/writer_mutex.c)
set(SG_BACKEND_LIBS PkgConfig::CK)
