# Examples: small programs on the public API only (lib/include).

# Several writer threads build one scene (one subtree merged as a detached
# subgraph) while a reader traverses it; checks what every snapshot shows.
add_executable(sg_writers writers.c)
target_link_libraries(sg_writers PRIVATE sg)

# Also a test, small enough for the sanitizer builds, so that the example's
# multi-writer workload runs under TSan and ASan in scripts/test-all.
add_test(NAME example_writers COMMAND sg_writers --writers 4 --boxes 40 --moves 20)
set_tests_properties(example_writers PROPERTIES TIMEOUT 300 LABELS "example"
  ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
