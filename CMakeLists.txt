cmake_minimum_required(VERSION 3.25)
project(sg VERSION 0.1.0 LANGUAGES C)
include(GNUInstallDirs)

# The synchronization backend is a build-time choice (variants/<name>/).
# SG_BACKENDS: the backends whose libraries this configure builds and
# installs, side by side; SG_SYNC: the one the tests, benchmarks and examples
# link (added to SG_BACKENDS if missing), and the shorthand for a build of
# that backend alone.
set(SG_SYNC "mutex" CACHE STRING "backend the tests, benchmarks and examples use: mutex (baseline), rcu or epoch")
set_property(CACHE SG_SYNC PROPERTY STRINGS mutex rcu epoch)
set(SG_BACKENDS "" CACHE STRING "backends to build and install, e.g. mutex;rcu;epoch (default: SG_SYNC)")
if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/variants/${SG_SYNC}/backend.cmake")
  message(FATAL_ERROR "SG_SYNC=${SG_SYNC}: no such backend in variants/")
endif()
if(NOT SG_SYNC IN_LIST SG_BACKENDS)
  list(PREPEND SG_BACKENDS ${SG_SYNC})
endif()
set(SG_SANITIZE "" CACHE STRING "sanitizer build: '', thread, or address (address+undefined+leak)")
option(SG_FUZZ "build the libFuzzer API fuzzer (needs clang; implies address+undefined)" OFF)
option(SG_WERROR "warnings are errors (the project's presets and CI; off for a user's build)" OFF)
option(SG_BUILD_TESTS "build the test suite (needs cmocka)" ON)
option(SG_BUILD_BENCH "build the benchmarks" ON)
option(SG_BUILD_EXAMPLES "build the examples" ON)
option(SG_BUILD_TOOLS "build the tools (sgview)" ON)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# cglm: our matrices live inside structs with no 16-byte alignment promise.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -D_GNU_SOURCE -DCGLM_ALL_UNALIGNED)
if(SG_WERROR)
  add_compile_options(-Werror)
endif()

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
# The MPI scale-out (sg/cluster.h) is optional: built when Open MPI is found.
option(SG_CLUSTER "build the MPI cluster module if MPI is found" ON)
if(SG_CLUSTER)
  find_package(MPI COMPONENTS C)
endif()

# The GL platforms a pipe may render on (OSMesa, EGL): cmake/platform.cmake.
include(cmake/platform.cmake)
# The libraries, their exports and how they install: cmake/sg_library.cmake.
include(cmake/sg_library.cmake)
foreach(b ${SG_BACKENDS})
  sg_add_backend(${b})
endforeach()
sg_install_common()

# What the tests, benchmarks and examples link: the static libraries of
# SG_SYNC (the tests call internals that the shared ones do not export).
add_library(sg ALIAS sg-${SG_SYNC}-static)
if(MPI_C_FOUND)
  add_library(sg_cluster ALIAS sg-cluster-${SG_SYNC}-static)
  message(STATUS "sg_cluster: MPI ${MPI_C_VERSION} (${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "sg_cluster: MPI not found, the cluster module and its tests are skipped")
endif()
message(STATUS "sg: backends ${SG_BACKENDS}; tests, benchmarks and examples on ${SG_SYNC}")

if(SG_BUILD_TESTS)
  pkg_check_modules(CMOCKA IMPORTED_TARGET cmocka)
  if(NOT CMOCKA_FOUND)
    message(FATAL_ERROR "the tests need cmocka (Debian: libcmocka-dev); "
            "-DSG_BUILD_TESTS=OFF builds the library without them")
  endif()
  enable_testing()
  add_subdirectory(tests)
  if(SG_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
endif()
if(SG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SG_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SG_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

# The API reference (target sg_docs, test "docs"), when doxygen is found.
add_subdirectory(docs/api)

# Debian packages (cpack -G DEB): last, since CPack takes the list of
# install components as it stands when it is included (tools, examples).
include(cmake/sg_package.cmake)
