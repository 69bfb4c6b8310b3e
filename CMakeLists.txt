cmake_minimum_required(VERSION 3.25)
project(sg VERSION 0.1.0 LANGUAGES C)

# The synchronization backend is a build-time choice (variants/<name>/).
set(SG_SYNC "mutex" CACHE STRING "synchronization backend: mutex (baseline) or rcu")
set_property(CACHE SG_SYNC PROPERTY STRINGS mutex rcu)
if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/variants/${SG_SYNC}")
  message(FATAL_ERROR "SG_SYNC=${SG_SYNC}: no such backend in variants/")
endif()
set(SG_SANITIZE "" CACHE STRING "sanitizer build: '', thread, or address (address+undefined+leak)")

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# cglm: our matrices live inside structs with no 16-byte alignment promise.
add_compile_options(-Wall -Wextra -Werror -Wno-unused-parameter -D_GNU_SOURCE -DCGLM_ALL_UNALIGNED)

if(SG_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(SG_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(NOT SG_SANITIZE STREQUAL "")
  message(FATAL_ERROR "SG_SANITIZE=${SG_SANITIZE}: use '', thread or address")
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(CGLM REQUIRED IMPORTED_TARGET cglm)
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
find_package(meshoptimizer REQUIRED)
include(variants/${SG_SYNC}/backend.cmake)

file(GLOB SG_CORE_SOURCES CONFIGURE_DEPENDS lib/src/*.c lib/src/render/*.c)
add_library(sg STATIC ${SG_CORE_SOURCES} ${SG_BACKEND_SOURCES})
target_include_directories(sg PUBLIC lib/include PRIVATE lib/src)
target_link_libraries(sg PUBLIC PkgConfig::CGLM PkgConfig::OSMESA PkgConfig::SPNG PkgConfig::ASSIMP
                      meshoptimizer::meshoptimizer Threads::Threads m
                      PRIVATE ${SG_BACKEND_LIBS})

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
add_subdirectory(examples)
