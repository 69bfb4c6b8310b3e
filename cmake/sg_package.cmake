# sg_package.cmake — Debian packages: `cpack -G DEB` in a build folder.
#
# Per backend B (SG_BACKENDS):
#   libsg-B0            lib_B          libsg-B.so.0 (Depends from dpkg-shlibdeps)
#   libsg-cluster-B0    lib_cluster_B  libsg-cluster-B.so.0, where MPI was found
#   libsg-B-dev         dev_B          libsg-B.so, libsg-B.a (and the cluster's),
#                                      sg-B.pc, the CMake targets of B
# and, common to every backend:
#   libsg-dev           dev            the headers, sgConfig.cmake
#   sg-tools            tools          programs installed with COMPONENT tools
# The -dev packages depend on the Debian -dev packages of the libraries that
# the static libraries and sgConfig.cmake / Requires.private look for.
set(CPACK_PACKAGE_NAME sg)
set(CPACK_PACKAGE_VENDOR "sg developers")
set(CPACK_PACKAGE_CONTACT "sg developers <sg@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "thread-safe scene graph library (C11, OSMesa and EGL)")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION libs)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)

set(_v "(= ${PROJECT_VERSION})")
set(_major ${PROJECT_VERSION_MAJOR})
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libsg-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
list(JOIN SG_PLATFORM_DEB ", " _sg_platform_deb)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "pkg-config, libcglm-dev, ${_sg_platform_deb}, libspng-dev, libassimp-dev, libmeshoptimizer-dev")
set(CPACK_COMPONENT_DEV_DESCRIPTION "sg scene graph: headers and CMake package (common to every backend)")
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME sg-tools)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SECTION graphics)

# The -dev package of each backend's own pkg-config modules.
set(_sg_dev_of_mutex "")
set(_sg_dev_of_rcu ", liburcu-dev")
set(_sg_dev_of_epoch ", libck-dev")
foreach(b ${SG_BACKENDS})
  string(TOUPPER ${b} B)
  set(CPACK_DEBIAN_LIB_${B}_PACKAGE_NAME libsg-${b}${_major})
  set(CPACK_COMPONENT_LIB_${B}_DESCRIPTION "sg scene graph, ${b} backend: shared library")
  set(CPACK_DEBIAN_DEV_${B}_PACKAGE_NAME libsg-${b}-dev)
  set(CPACK_DEBIAN_DEV_${B}_PACKAGE_SECTION libdevel)
  set(CPACK_COMPONENT_DEV_${B}_DESCRIPTION "sg scene graph, ${b} backend: static and development files")
  set(deps "libsg-${b}${_major} ${_v}, libsg-dev ${_v}${_sg_dev_of_${b}}")
  if(MPI_C_FOUND)
    set(CPACK_DEBIAN_LIB_CLUSTER_${B}_PACKAGE_NAME libsg-cluster-${b}${_major})
    set(CPACK_COMPONENT_LIB_CLUSTER_${B}_DESCRIPTION "sg scene graph, ${b} backend: MPI module (shared)")
    string(APPEND deps ", libsg-cluster-${b}${_major} ${_v}")
    set(CPACK_DEBIAN_DEV_${B}_PACKAGE_SUGGESTS libopenmpi-dev)
  endif()
  set(CPACK_DEBIAN_DEV_${B}_PACKAGE_DEPENDS "${deps}")
endforeach()
include(CPack)
