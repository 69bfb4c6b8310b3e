cmake_minimum_required(VERSION 3.25)
project(sg VERSION 0.1.0 LANGUAGES C)

# The synchronization backend is a build-time choice (variants/<name>/).
set(SG_SYNC "mutex" CACHE STRING "synchronization backend: mutex (baseline), rcu or epoch")
set_property(CACHE SG_SYNC PROPERTY STRINGS mutex rcu epoch)
if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/variants/${SG_SYNC}")
  message(FATAL_ERROR "SG_SYNC=${SG_SYNC}: no such backend in variants/")
endif()
set(SG_SANITIZE "" CACHE STRING "sanitizer build: '', thread, or address (address+undefined+leak)")
option(SG_FUZZ "build the libFuzzer API fuzzer (needs clang; implies address+undefined)" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# cglm: our matrices live inside structs with no 16-byte alignment promise.
add_compile_options(-Wall -Wextra -Werror -Wno-unused-parameter -D_GNU_SOURCE -DCGLM_ALL_UNALIGNED)

if(SG_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SG_FUZZ needs clang: -DCMAKE_C_COMPILER=clang (presets fuzz-*)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(SG_SANITIZE STREQUAL "thread")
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
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(ASSIMP REQUIRED IMPORTED_TARGET assimp)
find_package(meshoptimizer REQUIRED)
include(variants/${SG_SYNC}/backend.cmake)

# --- GL platforms (issue 21): OSMesa and/or EGL, chosen per pipe at run time.
include(cmake/platform.cmake)
file(GLOB SG_CORE_SOURCES CONFIGURE_DEPENDS lib/src/*.c lib/src/render/*.c)
list(FILTER SG_CORE_SOURCES EXCLUDE REGEX "/render/platform[^/]*\\.c$")
# --- end GL platforms
add_library(sg STATIC ${SG_CORE_SOURCES} ${SG_PLATFORM_SOURCES} ${SG_BACKEND_SOURCES})
target_include_directories(sg PUBLIC lib/include PRIVATE lib/src)
target_link_libraries(sg PUBLIC PkgConfig::CGLM PkgConfig::SPNG PkgConfig::ASSIMP
                      meshoptimizer::meshoptimizer Threads::Threads m
                      PRIVATE ${SG_BACKEND_LIBS} ${SG_PLATFORM_LIBS})

# The MPI scale-out (sg/cluster.h) is optional: built when Open MPI is found.
option(SG_CLUSTER "build the MPI cluster module if MPI is found" ON)
if(SG_CLUSTER)
  find_package(MPI COMPONENTS C)
endif()
if(MPI_C_FOUND)
  add_library(sg_cluster STATIC lib/src/cluster/cluster.c)
  target_include_directories(sg_cluster PRIVATE lib/src)
  target_link_libraries(sg_cluster PUBLIC sg MPI::MPI_C)
  message(STATUS "sg_cluster: MPI ${MPI_C_VERSION} (${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "sg_cluster: MPI not found, the cluster module and its tests are skipped")
endif()

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
add_subdirectory(examples)
if(SG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
