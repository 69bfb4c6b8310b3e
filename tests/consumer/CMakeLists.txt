# A user's project: built out of tree against an installed sg
# (tests/consumer/run.sh), once linking the shared library, once the static;
# with SG_CLUSTER, once more through the MPI module's library.
cmake_minimum_required(VERSION 3.25)
project(sg_consumer LANGUAGES C)
set(SG_BACKEND "rcu" CACHE STRING "the backend to link")
option(SG_CLUSTER "also link sg::cluster-<backend>" OFF)

find_package(sg 0.1 REQUIRED COMPONENTS ${SG_BACKEND})
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE sg::${SG_BACKEND})
add_executable(consumer_static consumer.c)
target_link_libraries(consumer_static PRIVATE sg::${SG_BACKEND}-static)
if(SG_CLUSTER)
  find_package(sg 0.1 REQUIRED COMPONENTS cluster-${SG_BACKEND})
  add_executable(consumer_cluster consumer.c)
  target_link_libraries(consumer_cluster PRIVATE sg::cluster-${SG_BACKEND})
endif()
