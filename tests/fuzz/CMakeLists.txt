# libFuzzer API-sequence fuzzer: built only with -DSG_FUZZ=ON and clang
# (presets fuzz-mutex, fuzz-rcu).  scripts/fuzz runs it.
add_executable(fuzz_api fuzz_api.c)
target_link_libraries(fuzz_api PRIVATE sg)
target_compile_options(fuzz_api PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_api PRIVATE -fsanitize=fuzzer)
add_test(NAME fuzz_api_short
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz --bin $<TARGET_FILE:fuzz_api> 20)
set_tests_properties(fuzz_api_short PROPERTIES TIMEOUT 300 LABELS fuzz)

# Model-bytes fuzzer (fuzz_model.c): OBJ, PLY, STL, glTF, glb through
# sg_model_load with small limits; corpus tests/fuzz/corpus_model.
add_executable(fuzz_model fuzz_model.c)
target_link_libraries(fuzz_model PRIVATE sg)
target_compile_options(fuzz_model PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_model PRIVATE -fsanitize=fuzzer)
add_test(NAME fuzz_model_short
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz --model --bin $<TARGET_FILE:fuzz_model> 20)
set_tests_properties(fuzz_model_short PROPERTIES TIMEOUT 300 LABELS fuzz)
