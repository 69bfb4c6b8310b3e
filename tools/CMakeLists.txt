# Tools installed with the library: sgview, the viewer (writes PNG frames).
include(GNUInstallDirs)

# The benchmark scene is shared with bench/, not copied.
add_executable(sgview sgview/main.c sgview/opts.c sgview/world.c sgview/writers.c sgview/display.c
               sgview/stats.c sgview/interact.c ${PROJECT_SOURCE_DIR}/bench/scene_boxes.c)
target_include_directories(sgview PRIVATE sgview ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(sgview PRIVATE sg)
# --window (sgview/window.c) where Xlib is found; without it sgview still
# writes images and refuses --window with a message.
find_package(X11)
if(X11_FOUND)
  target_sources(sgview PRIVATE sgview/window.c)
  target_compile_definitions(sgview PRIVATE SGV_HAVE_X11)
  target_link_libraries(sgview PRIVATE X11::X11)
endif()
install(TARGETS sgview RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)

# Its options and exit codes (tests/test_sgview.sh): small images, few frames.
add_test(NAME test_sgview COMMAND bash ${PROJECT_SOURCE_DIR}/tests/test_sgview.sh $<TARGET_FILE:sgview>)
set_tests_properties(test_sgview PROPERTIES TIMEOUT 600 LABELS "tool"
  ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")

# --window, driven under Xvfb by xdotool and checked from screenshots
# (tests/window/).  In the plain and TSan builds: Xlib and Xvfb are not
# built for ASan, and the window adds nothing the ASan builds of the
# viewer's other paths do not already check.
if(X11_FOUND AND NOT SG_SANITIZE STREQUAL "address" AND NOT SG_FUZZ)
  add_test(NAME test_sgview_window COMMAND bash ${PROJECT_SOURCE_DIR}/tests/window/test_sgview_window.sh
           $<TARGET_FILE:sgview>)
  set_tests_properties(test_sgview_window PROPERTIES TIMEOUT 300 LABELS "tool"
    ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
endif()
