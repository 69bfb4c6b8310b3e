# sg_library.cmake — the libraries a configure builds, and how they install.
#
# The core (lib/src, lib/src/render) has no backend #ifdef: it is compiled
# once, as the object library sg_core, and linked into every backend's
# libraries.  sg_add_backend(B) makes, from variants/B/backend.cmake:
#
#   sg-B         libsg-B.so.<major>   exported as sg::B
#   sg-B-static  libsg-B.a            exported as sg::B-static
#
# and, where MPI was found, the MPI module (sg/cluster.h):
#
#   sg-cluster-B         libsg-cluster-B.so: the core, the backend and the
#                        module in one library (the module calls the core's
#                        internals, which libsg-B.so does not export)
#   sg-cluster-B-static  libsg-cluster-B.a: the module alone, linking
#                        sg::B-static
#
# Each backend has its own export set (sg-B-targets.cmake) and pkg-config
# files (sg-B.pc, sg-cluster-B.pc), so that a package per backend ships
# only its own.
#
# Exports.  A shared library exports the functions the public headers
# declare and nothing else, through a version script generated from those
# headers at build time (cmake/sg_exports.cmake), not -fvisibility=hidden
# and an export macro: the headers stay free of a macro on every
# declaration (they are the API's documentation), and a function is
# exported by declaring it in lib/include/sg/, the only place that says
# what the API is.  tests/test_exports.sh checks the result against gcc's
# own reading of the headers.
#
# Whoever installs more (a program in tools/, say) includes nothing:
# GNUInstallDirs is included at the top level, so
#   install(TARGETS prog RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
# installs it, and cpack puts component `tools` in the package sg-tools.

# Every pkg-config dependency of the library, PREFIX=module: found here as
# PkgConfig::PREFIX, found again by the installed sgConfig.cmake under the
# same names, and listed in the .pc files' Requires.private.
set(SG_LIB_PKG CGLM=cglm ${SG_PLATFORM_PKG} SPNG=spng ASSIMP=assimp)

# sg_pkg_targets(out pairs...): pkg_check_modules for each PREFIX=module.
macro(sg_pkg_targets out)
  set(${out} "")
  foreach(pair ${ARGN})
    string(REGEX MATCH "^([^=]+)=(.+)$" _ "${pair}")
    set(_sg_prefix ${CMAKE_MATCH_1})
    if(NOT TARGET PkgConfig::${_sg_prefix})
      pkg_check_modules(${_sg_prefix} REQUIRED IMPORTED_TARGET ${CMAKE_MATCH_2})
    endif()
    list(APPEND ${out} PkgConfig::${_sg_prefix})
  endforeach()
endmacro()

find_package(Threads REQUIRED)
find_package(meshoptimizer REQUIRED)
sg_pkg_targets(SG_LIB_PKG_TARGETS ${SG_LIB_PKG})
# The library's link line, one place (the .pc files say it again below).
set(SG_LIB_DEPS ${SG_LIB_PKG_TARGETS} meshoptimizer::meshoptimizer Threads::Threads m)
set(SG_LIB_PC_LIBS "-lmeshoptimizer -lm -pthread")

set(SG_INCLUDE_DIR ${PROJECT_SOURCE_DIR}/lib/include)
file(GLOB SG_PUBLIC_HEADERS CONFIGURE_DEPENDS ${SG_INCLUDE_DIR}/sg/*.h)
set(SG_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sg)

# Position-independent code with no semantic interposition: the same
# objects go into the shared and the static libraries, and calls inside
# the library stay direct (inlinable) as in a non-PIC build.
file(GLOB SG_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lib/src/*.c
     ${PROJECT_SOURCE_DIR}/lib/src/render/*.c)
# The platforms' files are this build's choice (cmake/platform.cmake).
list(FILTER SG_CORE_SOURCES EXCLUDE REGEX "/render/platform[^/]*\\.c$")
list(APPEND SG_CORE_SOURCES ${SG_PLATFORM_SOURCES})
add_library(sg_core OBJECT ${SG_CORE_SOURCES})
function(sg_objects target)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE -fno-semantic-interposition)
  target_include_directories(${target} PRIVATE ${SG_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/lib/src)
  target_link_libraries(${target} PRIVATE ${ARGN})
endfunction()
sg_objects(sg_core ${SG_LIB_DEPS})

# The version scripts: one for the backend's library (every public header
# but sg/cluster.h), one for the cluster library (all of them).
set(SG_EXPORTS_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/sg_exports.cmake)
function(sg_version_script out node skip)
  set(file ${PROJECT_BINARY_DIR}/exports/${node}.map)
  add_custom_command(OUTPUT ${file}
    COMMAND ${CMAKE_COMMAND} -DCC=${CMAKE_C_COMPILER} -DINCLUDE=${SG_INCLUDE_DIR}
            -DOUT=${file} -DNODE=${node} -DSKIP=${skip} -P ${SG_EXPORTS_SCRIPT}
    DEPENDS ${SG_PUBLIC_HEADERS} ${SG_EXPORTS_SCRIPT}
    COMMENT "Exports of the shared library (${node}) from the public headers" VERBATIM)
  set(${out} ${file} PARENT_SCOPE)
endfunction()
sg_version_script(SG_MAP SG_${PROJECT_VERSION_MAJOR} cluster.h)
sg_version_script(SG_CLUSTER_MAP SG_CLUSTER_${PROJECT_VERSION_MAJOR} "")
add_custom_target(sg_exports DEPENDS ${SG_MAP} ${SG_CLUSTER_MAP})

# sg_shared(target map): soname, exports.
function(sg_shared target map)
  set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR} LINK_DEPENDS ${map})
  target_link_options(${target} PRIVATE "LINKER:--version-script=${map}")
  # Every dependency on the link line; not under a sanitizer, whose runtime
  # clang links into the program only.
  if(SG_SANITIZE STREQUAL "" AND NOT SG_FUZZ)
    target_link_options(${target} PRIVATE "LINKER:--no-undefined")
  endif()
  add_dependencies(${target} sg_exports)
endfunction()

function(sg_public target)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${SG_INCLUDE_DIR}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()

# sg_pc(name libs requires libs_private description): one pkg-config file.
function(sg_pc name libs requires libs_private description)
  set(SG_PC_NAME ${name})
  set(SG_PC_DESCRIPTION "${description}")
  set(SG_PC_LIBS "${libs}")
  set(SG_PC_REQUIRES_PRIVATE "${requires}")
  set(SG_PC_LIBS_PRIVATE "${libs_private}")
  file(RELATIVE_PATH SG_PC_UP /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/sg.pc.in ${PROJECT_BINARY_DIR}/pkgconfig/${name}.pc @ONLY)
endfunction()

# The modules of the pairs, space-separated (Requires.private).
function(sg_pc_modules out)
  set(mods "")
  foreach(pair ${ARGN})
    string(REGEX REPLACE "^[^=]+=" "" m "${pair}")
    string(APPEND mods " ${m}")
  endforeach()
  string(STRIP "${mods}" mods)
  set(${out} "${mods}" PARENT_SCOPE)
endfunction()

function(sg_add_backend b)
  if(NOT EXISTS ${PROJECT_SOURCE_DIR}/variants/${b}/backend.cmake)
    message(FATAL_ERROR "backend '${b}': no variants/${b}/backend.cmake")
  endif()
  include(${PROJECT_SOURCE_DIR}/variants/${b}/backend.cmake)
  sg_pkg_targets(pkg_targets ${SG_BACKEND_PKG})
  set(deps ${SG_LIB_DEPS} ${pkg_targets})

  add_library(sg_backend_${b} OBJECT ${SG_BACKEND_SOURCES})
  sg_objects(sg_backend_${b} ${deps})
  set(objs $<TARGET_OBJECTS:sg_core> $<TARGET_OBJECTS:sg_backend_${b}>)

  add_library(sg-${b} SHARED ${objs})
  sg_shared(sg-${b} ${SG_MAP})
  add_library(sg-${b}-static STATIC ${objs})
  set_target_properties(sg-${b}-static PROPERTIES OUTPUT_NAME sg-${b})
  foreach(t sg-${b} sg-${b}-static)
    sg_public(${t})
    target_link_libraries(${t} PRIVATE ${deps})
    string(REPLACE "sg-" "" export_name ${t})
    set_target_properties(${t} PROPERTIES EXPORT_NAME ${export_name})
  endforeach()
  set(targets sg-${b} sg-${b}-static)

  sg_pc_modules(requires ${SG_LIB_PKG} ${SG_BACKEND_PKG})
  sg_pc(sg-${b} "-lsg-${b}" "${requires}" "${SG_LIB_PC_LIBS}"
        "thread-safe scene graph, ${b} backend")
  set(pcs ${PROJECT_BINARY_DIR}/pkgconfig/sg-${b}.pc)

  if(MPI_C_FOUND)
    add_library(sg_cluster_${b} OBJECT ${PROJECT_SOURCE_DIR}/lib/src/cluster/cluster.c)
    sg_objects(sg_cluster_${b} ${deps} MPI::MPI_C)
    add_library(sg-cluster-${b} SHARED ${objs} $<TARGET_OBJECTS:sg_cluster_${b}>)
    sg_shared(sg-cluster-${b} ${SG_CLUSTER_MAP})
    # MPI is public: a program on ranks calls MPI itself (MPI_Init, mpi.h).
    target_link_libraries(sg-cluster-${b} PRIVATE ${deps} PUBLIC MPI::MPI_C)
    add_library(sg-cluster-${b}-static STATIC $<TARGET_OBJECTS:sg_cluster_${b}>)
    set_target_properties(sg-cluster-${b}-static PROPERTIES OUTPUT_NAME sg-cluster-${b})
    target_link_libraries(sg-cluster-${b}-static PUBLIC sg-${b}-static MPI::MPI_C)
    foreach(t sg-cluster-${b} sg-cluster-${b}-static)
      sg_public(${t})
      string(REPLACE "sg-" "" export_name ${t})
      set_target_properties(${t} PROPERTIES EXPORT_NAME ${export_name})
    endforeach()
    list(APPEND targets sg-cluster-${b} sg-cluster-${b}-static)
    # ompi-c: Open MPI's module (mpicc's line).
    sg_pc(sg-cluster-${b} "-lsg-cluster-${b}" "${requires} ompi-c" "${SG_LIB_PC_LIBS}"
          "thread-safe scene graph, ${b} backend, MPI module")
    list(APPEND pcs ${PROJECT_BINARY_DIR}/pkgconfig/sg-cluster-${b}.pc)
  endif()

  # Runtime (the .so.N) in lib_B and lib_cluster_B, the rest in dev_B
  # (cpack: libsg-B0, libsg-cluster-B0, libsg-B-dev).
  set(runtime_of_sg-${b} lib_${b})
  set(runtime_of_sg-${b}-static lib_${b})
  set(runtime_of_sg-cluster-${b} lib_cluster_${b})
  set(runtime_of_sg-cluster-${b}-static lib_cluster_${b})
  foreach(t ${targets})
    install(TARGETS ${t} EXPORT sg-${b}
      LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT ${runtime_of_${t}} NAMELINK_COMPONENT dev_${b}
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev_${b}
      INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endforeach()
  install(EXPORT sg-${b} NAMESPACE sg:: FILE sg-${b}-targets.cmake DESTINATION ${SG_CMAKE_DIR}
          COMPONENT dev_${b})
  file(WRITE ${PROJECT_BINARY_DIR}/sg-${b}-deps.cmake
       "# Generated: the pkg-config modules of backend ${b} (sgConfig.cmake).\n"
       "set(_sg_backend_pkg ${SG_BACKEND_PKG})\n")
  install(FILES ${PROJECT_BINARY_DIR}/sg-${b}-deps.cmake DESTINATION ${SG_CMAKE_DIR} COMPONENT dev_${b})
  install(FILES ${pcs} DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev_${b})
  set_property(GLOBAL APPEND PROPERTY SG_BACKENDS_BUILT ${b})
endfunction()

# The headers and the package file, common to every backend (cpack: libsg-dev).
function(sg_install_common)
  include(CMakePackageConfigHelpers)
  install(FILES ${SG_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sg COMPONENT dev)
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sgConfig.cmake.in
    ${PROJECT_BINARY_DIR}/sgConfig.cmake INSTALL_DESTINATION ${SG_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/sgConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/sgConfig.cmake ${PROJECT_BINARY_DIR}/sgConfigVersion.cmake
          DESTINATION ${SG_CMAKE_DIR} COMPONENT dev)
endfunction()
