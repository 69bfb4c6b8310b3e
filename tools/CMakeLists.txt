# Tools installed with the library: sgview, the viewer (writes PNG frames).
include(GNUInstallDirs)

# The benchmark scene is shared with bench/, not copied.
add_executable(sgview sgview/main.c sgview/opts.c sgview/world.c sgview/writers.c sgview/display.c
               sgview/stats.c ${PROJECT_SOURCE_DIR}/bench/scene_boxes.c)
target_include_directories(sgview PRIVATE sgview ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(sgview PRIVATE sg)
install(TARGETS sgview RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Its options and exit codes (tests/test_sgview.sh): small images, few frames.
add_test(NAME test_sgview COMMAND bash ${PROJECT_SOURCE_DIR}/tests/test_sgview.sh $<TARGET_FILE:sgview>)
set_tests_properties(test_sgview PROPERTIES TIMEOUT 600 LABELS "tool"
  ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
