# One suite, compiled and run against whichever backend this build has.
# sg_test(name [LABELS ...] [TIMEOUT s] [RUN program] [ARGS ...]): builds name.c
# and runs it; with RUN, runs that test's program instead (with ARGS), and an
# exit status of 77 counts as skipped.
function(sg_test name)
  cmake_parse_arguments(T "" "TIMEOUT;RUN" "LABELS;ARGS" ${ARGN})
  if(T_RUN)
    add_test(NAME ${name} COMMAND ${T_RUN} ${T_ARGS})
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  else()
    add_executable(${name} ${name}.c)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
    target_link_libraries(${name} PRIVATE sg PkgConfig::CMOCKA)
    add_test(NAME ${name} COMMAND ${name} ${T_ARGS})
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}"
    ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true;CMOCKA_MESSAGE_OUTPUT=stdout")
  if(SG_SANITIZE STREQUAL "thread")
    # Stop at the first report, with both stacks of a lock-order inversion.
    # Appended to whatever TSAN_OPTIONS the caller set (presets,
    # scripts/test-all), not in place of it.
    set_property(TEST ${name} PROPERTY ENVIRONMENT_MODIFICATION
      "TSAN_OPTIONS=string_append::halt_on_error=1:second_deadlock_stack=1")
  endif()
endfunction()

sg_test(test_image LABELS unit)
sg_test(test_handles LABELS unit)

# Renderer tests (golden images live in tests/golden).
foreach(t test_render test_render_cache test_render_stress test_frame_accuracy test_model test_pick test_subtree_lock test_wall)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.c)
    sg_test(${t} LABELS render)
    target_compile_definitions(${t} PRIVATE SG_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
  endif()
endforeach()
# Model files the fuzzer found that Assimp cannot take (tests/models).
if(TARGET test_model)
  target_compile_definitions(test_model PRIVATE SG_TEST_MODELS="${CMAKE_CURRENT_SOURCE_DIR}/models")
endif()

# The core suite (one source for every backend).  unit: single calls, their
# error paths, allocation-failure injection.  stress: threads, each test
# bounded by time (SG_STRESS_SCALE stretches it), so it ends under TSan too.
sg_test(test_scene LABELS unit)
sg_test(test_node LABELS unit)
sg_test(test_params LABELS unit)
sg_test(test_prim LABELS unit)
sg_test(test_texture LABELS unit)
sg_test(test_txn LABELS unit)
sg_test(test_locks LABELS unit)
sg_test(test_fault LABELS unit)
sg_test(test_repl LABELS unit)
sg_test(test_concurrency LABELS stress)
sg_test(test_keys LABELS stress)
# Each backend's half of the overlap test is its own ctest entry, skipped
# (not passed) on the other backend.
sg_test(test_overlap LABELS stress ARGS common)
sg_test(test_overlap_rcu LABELS stress RUN test_overlap ARGS rcu)
sg_test(test_overlap_mutex LABELS stress RUN test_overlap ARGS mutex)
sg_test(test_memory LABELS stress)

# Outside the suite on purpose: scripts/planted-race runs it under TSan and
# passes only if TSan reports the race planted in it.
add_executable(planted_race planted_race.c)
target_include_directories(planted_race PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(planted_race PRIVATE sg)

# The benchmark's own logic (bench/): JSON, detectors, arguments, compare.
add_test(NAME test_bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench.sh ${PROJECT_BINARY_DIR})
set_tests_properties(test_bench PROPERTIES TIMEOUT 600 LABELS bench)

# The MPI module (sg/cluster.h), under mpirun on loopback: only where MPI
# was found (the install script installs Open MPI, so CI runs them).
if(TARGET sg_cluster)
  add_executable(test_cluster mpi/test_cluster.c)
  target_include_directories(test_cluster PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
  target_link_libraries(test_cluster PRIVATE sg_cluster)
  set(run ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run.sh $<TARGET_FILE:test_cluster>)
  foreach(np 2 4)
    foreach(c wall wall-latency writers torn torn-latency)
      add_test(NAME test_mpi_${c}_np${np} COMMAND ${run} ${np} ${c} ok)
    endforeach()
  endforeach()
  # A deeper pipeline: three frames' collectives in flight (nokeep: with
  # every frame syncing, so that they are dropped each frame).
  foreach(c wall-latency3 torn-latency3 torn-nokeep)
    add_test(NAME test_mpi_${c}_np4 COMMAND ${run} 4 ${c} ok)
  endforeach()
  add_test(NAME test_mpi_timeout_np2 COMMAND ${run} 2 timeout abort "refused as expected: .*within 1500 ms")
  add_test(NAME test_mpi_diverge_np2 COMMAND ${run} 2 diverge abort "did not apply")
  add_test(NAME test_mpi_die_np2 COMMAND ${run} 2 die died)
  get_property(mpi_tests DIRECTORY PROPERTY TESTS)
  list(FILTER mpi_tests INCLUDE REGEX "^test_mpi_")
  set_tests_properties(${mpi_tests} PROPERTIES TIMEOUT 150 LABELS mpi
    ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true")
else()
  add_test(NAME test_mpi_skipped COMMAND sh -c "echo 'MPI not found: the cluster tests are skipped'; exit 77")
  set_tests_properties(test_mpi_skipped PROPERTIES SKIP_RETURN_CODE 77 LABELS mpi)
endif()
