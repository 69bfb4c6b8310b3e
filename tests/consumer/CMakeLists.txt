# A user's project: built out of tree against an installed sg
# (tests/consumer/run.sh), once linking the shared library, once the static.
cmake_minimum_required(VERSION 3.25)
project(sg_consumer LANGUAGES C)
set(SG_BACKEND "rcu" CACHE STRING "the backend to link")

find_package(sg 0.1 REQUIRED COMPONENTS ${SG_BACKEND})
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE sg::${SG_BACKEND})
add_executable(consumer_static consumer.c)
target_link_libraries(consumer_static PRIVATE sg::${SG_BACKEND}-static)
