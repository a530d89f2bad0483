# libFuzzer targets of the three readers (docs/robustness.md, "Fuzzing"). Needs clang:
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DWETDEM_FUZZ=ON \
#         -DWETDEM_TESTS=OFF -DWETDEM_BENCH=OFF
#   cmake --build build-fuzz --target fuzzers
#   build-fuzz/bin/fuzz_case_file -max_total_time=600 -timeout=10 <new corpus dir> \
#         tests/fuzz/corpus/case_file
# The library sources are compiled again into wetdem_fuzz_core with the fuzzer's instrumentation
# and AddressSanitizer + UndefinedBehaviorSanitizer; toml++ is compiled header-only into it so the
# TOML parser is instrumented too.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "WETDEM_FUZZ=ON needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()

set(WETDEM_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
get_target_property(wetdem_core_sources wetdem_core SOURCES)
list(TRANSFORM wetdem_core_sources PREPEND ${PROJECT_SOURCE_DIR}/src/)
add_library(wetdem_fuzz_core STATIC EXCLUDE_FROM_ALL ${wetdem_core_sources})
target_include_directories(wetdem_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests
                           PRIVATE ${PROJECT_BINARY_DIR}/src/generated)
target_compile_definitions(wetdem_fuzz_core PUBLIC TOML_HEADER_ONLY=1)
target_compile_options(wetdem_fuzz_core PUBLIC ${WETDEM_FUZZ_FLAGS})
target_link_libraries(wetdem_fuzz_core
  PUBLIC OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json ZLIB::ZLIB
  PRIVATE wetdem_warnings)

add_custom_target(fuzzers)
foreach(target case_file particle_csv checkpoint)
  add_executable(fuzz_${target} EXCLUDE_FROM_ALL fuzz_${target}.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE WETDEM_LIBFUZZER)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${target} PRIVATE wetdem_fuzz_core wetdem_warnings)
  add_dependencies(fuzzers fuzz_${target})
endforeach()
