# One suite, compiled and run against whichever backend this build has.

# A test that applies to one kind of backend selects itself by what the
# backend promises (sg_backend_caps(), through sgt.h), not by its name.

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

# Renderer tests (golden images live in tests/golden).  Each runs on
# OSMesa (SG_PLATFORM=osmesa; EGL in a build without OSMesa) and, in the
# plain and TSan builds, again as <name>_egl on EGL (surfaceless, llvmpipe):
# the ASan and fuzz builds run EGL through test_platform alone, to keep CI
# time (README).
set(sg_render_tests test_render test_render_cache test_render_stress test_frame_accuracy test_model test_pick
    test_subtree_lock test_wall)
if(SG_HAVE_OSMESA)
  set(sg_first_platform osmesa)
else()
  set(sg_first_platform egl)
endif()
foreach(t ${sg_render_tests})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${t}.c)
    sg_test(${t} LABELS render)
    target_compile_definitions(${t} PRIVATE SG_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT "SG_PLATFORM=${sg_first_platform}")
    if(SG_HAVE_EGL AND SG_HAVE_OSMESA AND NOT SG_SANITIZE STREQUAL "address" AND NOT SG_FUZZ)
      sg_test(${t}_egl LABELS render RUN ${t})
      set_property(TEST ${t}_egl APPEND PROPERTY ENVIRONMENT "SG_PLATFORM=egl")
    endif()
  endif()
endforeach()
# Every platform against every other, selection, threads, teardown.
sg_test(test_platform LABELS render)
target_compile_definitions(test_platform PRIVATE SG_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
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
sg_test(test_ids LABELS unit)
sg_test(test_concurrency LABELS stress)
sg_test(test_keys LABELS stress)
# Each backend's half of the overlap test is its own ctest entry, skipped
# (not passed) on the other backend.
sg_test(test_overlap LABELS stress ARGS common)
sg_test(test_overlap_rcu LABELS stress RUN test_overlap ARGS rcu)
sg_test(test_overlap_mutex LABELS stress RUN test_overlap ARGS mutex)
sg_test(test_memory LABELS stress)
sg_test(test_fanout LABELS stress)
sg_test(test_recycle LABELS stress)
# Past 2^22 nodes (800 MB a scene): plain builds only, as the sanitizers'
# shadow memory would make it several GB (README).
if(SG_SANITIZE STREQUAL "" AND NOT SG_FUZZ)
  sg_test(test_big LABELS stress)
endif()

# Outside the suite on purpose: scripts/planted-race runs it under TSan and
# passes only if TSan reports the race planted in it.
add_executable(planted_race planted_race.c)
target_include_directories(planted_race PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(planted_race PRIVATE sg)

# The benchmark's own logic (bench/): JSON, detectors, arguments, compare.
add_test(NAME test_bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench.sh ${PROJECT_BINARY_DIR})
set_tests_properties(test_bench PROPERTIES TIMEOUT 600 LABELS bench)

# The shared libraries export the public headers' functions, no more, no
# fewer (every build: the sanitizers must not change what is exported).
set(shared_libs "")
foreach(b ${SG_BACKENDS})
  list(APPEND shared_libs $<TARGET_FILE:sg-${b}>)
  if(TARGET sg-cluster-${b})
    list(APPEND shared_libs $<TARGET_FILE:sg-cluster-${b}>)
  endif()
endforeach()
add_test(NAME test_exports COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_exports.sh
         ${PROJECT_SOURCE_DIR}/lib/include ${shared_libs})
set_tests_properties(test_exports PROPERTIES TIMEOUT 60 LABELS unit)

# A user's program against the installed library, per backend built
# (tests/consumer/run.sh).  Plain builds only: an installed sanitizer build
# would need the sanitizer's flags in the consumer too.
if(SG_SANITIZE STREQUAL "" AND NOT SG_FUZZ)
  # What pkg-config --static must list for this build's GL platforms.
  set(sg_platform_l "")
  if(SG_HAVE_OSMESA)
    string(APPEND sg_platform_l " -lOSMesa")
  endif()
  if(SG_HAVE_EGL)
    string(APPEND sg_platform_l " -lEGL")
  endif()
  foreach(b ${SG_BACKENDS})
    add_test(NAME test_consumer_${b} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh
             ${PROJECT_BINARY_DIR} ${CMAKE_C_COMPILER} ${b})
    set_tests_properties(test_consumer_${b} PROPERTIES TIMEOUT 300 LABELS consumer
      ENVIRONMENT "MESA_SHADER_CACHE_DISABLE=true;SG_CONSUMER_PLATFORM_LIBS=${sg_platform_l}")
  endforeach()
endif()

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

# The library's malloc setting (sg/pipe.h "Memory"), each case its own
# process (the setting is per process).  glibc's allocator only: not in the
# sanitizer or fuzz builds, whose allocators replace it.
if(SG_SANITIZE STREQUAL "" AND NOT SG_FUZZ)
  add_executable(test_malloc_tune test_malloc_tune.c)
  target_link_libraries(test_malloc_tune PRIVATE sg)
  set(mt_env "MESA_SHADER_CACHE_DISABLE=true")
  add_test(NAME malloc_tune_default COMMAND test_malloc_tune kept)
  add_test(NAME malloc_tune_env_off COMMAND test_malloc_tune trimmed)
  add_test(NAME malloc_tune_config_off COMMAND test_malloc_tune trimmed --keep-malloc)
  add_test(NAME malloc_tune_user_tunable COMMAND test_malloc_tune trimmed)
  set_tests_properties(malloc_tune_default malloc_tune_config_off PROPERTIES LABELS unit ENVIRONMENT "${mt_env}")
  set_tests_properties(malloc_tune_env_off PROPERTIES LABELS unit ENVIRONMENT "${mt_env};SG_MALLOC_TUNE=0")
  # The user's own threshold (glibc's default, 128 KiB) stands.
  set_tests_properties(malloc_tune_user_tunable PROPERTIES LABELS unit
    ENVIRONMENT "${mt_env};GLIBC_TUNABLES=glibc.malloc.trim_threshold=131072")
endif()
