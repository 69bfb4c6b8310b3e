add_executable(floor floor.c ${PROJECT_SOURCE_DIR}/lib/src/image.c)
target_include_directories(floor PRIVATE ${PROJECT_SOURCE_DIR}/lib/include ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(floor PRIVATE sg)
