# Examples: small programs on the public API only (lib/include), each built
# and run by the suite (label "example").
set(ex_env "MESA_SHADER_CACHE_DISABLE=true")
set(ex_model /usr/share/assimp/models/OBJ/WusonOBJ.obj) # Debian's assimp-testmodels

# Several writer threads build one scene (one subtree merged as a detached
# subgraph) while a reader traverses it; checks what every snapshot shows.
add_executable(sg_writers writers.c)
target_link_libraries(sg_writers PRIVATE sg)

# Also a test, small enough for the sanitizer builds, so that the example's
# multi-writer workload runs under TSan and ASan in scripts/test-all.
add_test(NAME example_writers COMMAND sg_writers --writers 4 --boxes 40 --moves 20)
set_tests_properties(example_writers PROPERTIES TIMEOUT 300 LABELS "example" ENVIRONMENT "${ex_env}")

# sg_example(name source ARGS...): builds it; a test runs it with a model and
# an output file, then checks that it exited 0 and wrote a real image
# (tests/png_check.py: decodable, not one colour).
function(sg_example name src)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sg)
  set(png ${CMAKE_CURRENT_BINARY_DIR}/${name}.png)
  add_test(NAME example_${name} COMMAND sh -c
    "rm -f \"$2\" && \"$0\" \"$1\" \"$2\" ${ARGN} && python3 \"$3\" \"$2\""
    $<TARGET_FILE:${name}> ${ex_model} ${png} ${PROJECT_SOURCE_DIR}/tests/png_check.py)
  set_tests_properties(example_${name} PROPERTIES TIMEOUT 300 LABELS "example" ENVIRONMENT "${ex_env}")
endfunction()

# The smallest program: load a model, draw one frame, save it.
sg_example(sg_hello_model hello_model.c)
# A pipe renders while writer threads commit transactions.
sg_example(sg_pipe_writers pipe_writers.c 3)
# A 2x2 wall of tiles, red-blue stereo.
sg_example(sg_wall wall.c)

# The sources are installed beside the headers (the -dev package), as
# programs to copy from; tests/consumer builds them against the install.
include(GNUInstallDirs)
install(FILES hello_model.c pipe_writers.c wall.c writers.c
        DESTINATION ${CMAKE_INSTALL_DATADIR}/sg/examples COMPONENT dev)
