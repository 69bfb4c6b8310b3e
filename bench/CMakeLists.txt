# The hand-written OSMesa floor and the workload driver.
add_executable(floor floor.c json.c ${PROJECT_SOURCE_DIR}/lib/src/image.c)
target_include_directories(floor PRIVATE ${PROJECT_SOURCE_DIR}/lib/include ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(floor PRIVATE sg)

add_executable(sgbench sgbench.c scene_boxes.c edits.c json.c)
target_link_libraries(sgbench PRIVATE sg)

# Scale-out (sg/cluster.h): the same wall as threads or as MPI ranks.
if(TARGET sg_cluster)
  add_executable(mpibench mpibench.c scene_boxes.c json.c)
  target_link_libraries(mpibench PRIVATE sg_cluster)
endif()

# A user's program: the benchmark scene on one default pipe, no settings of
# its own (scripts/compare sets it against sgbench).
add_executable(plain plain.c scene_boxes.c json.c)
target_link_libraries(plain PRIVATE sg)
