# docs/api — the API reference (Doxygen HTML from lib/include/sg/*.h), built
# by the target sg_docs into <build>/docs/api/html/index.html.  Doxygen is a
# documentation tool, not a build dependency: without it the target and its
# test are left out, and configure says so.
find_package(Doxygen QUIET)
if(NOT DOXYGEN_FOUND)
  message(STATUS "sg_docs: doxygen not found, the API reference and its test are skipped")
  return()
endif()

set(SG_DOCS_OUT "${CMAKE_CURRENT_BINARY_DIR}")
configure_file(Doxyfile.in "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile" @ONLY)

# Always runs (a second or two): doxygen exits non-zero on any warning
# (WARN_AS_ERROR = FAIL_ON_WARNINGS), so a stale "up to date" can never
# hide one.
add_custom_target(sg_docs
  COMMAND Doxygen::doxygen "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}"
  COMMENT "API reference: ${CMAKE_CURRENT_BINARY_DIR}/html/index.html"
  VERBATIM)

# The suite checks that the reference builds without a warning.  Plain
# builds only: a sanitizer changes nothing doxygen reads.
if(SG_SANITIZE STREQUAL "" AND NOT SG_FUZZ)
  add_test(NAME docs
           COMMAND Doxygen::doxygen "${CMAKE_CURRENT_BINARY_DIR}/Doxyfile"
           WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
  set_tests_properties(docs PROPERTIES LABELS docs)
endif()
