add_executable(wetdem_bench wetdem_bench.cpp)
target_link_libraries(wetdem_bench PRIVATE wetdem_core wetdem_warnings)

# Every part of the bench once, from a drum run for 5 ms only (its own cache), a few steps each:
# a check that the bench still runs (the timings mean nothing).
if(WETDEM_TESTS)
  add_test(NAME bench_smoke
           COMMAND $<TARGET_FILE:wetdem_bench> --flowing-time 0.005
                   --cache ${CMAKE_BINARY_DIR}/bench-smoke-cache --steps 3 --repeats 1
                   --scaling --max-particles 20000)
  add_test(NAME bench_smoke_rebuilds
           COMMAND $<TARGET_FILE:wetdem_bench> --flowing-time 0.005
                   --cache ${CMAKE_BINARY_DIR}/bench-smoke-cache --repeats 1 --rebuilds)
  set_tests_properties(bench_smoke_rebuilds PROPERTIES DEPENDS bench_smoke)
  set_tests_properties(bench_smoke bench_smoke_rebuilds PROPERTIES RESOURCE_LOCK bench_smoke_cache)
endif()

# What compressing a run's outputs costs and saves, on a run directory written uncompressed.
add_executable(wetdem_bench_outputs output_compression.cpp)
target_link_libraries(wetdem_bench_outputs PRIVATE wetdem_core wetdem_warnings)

# What a mesh wall's size costs a contact query (1e3 against 1e5 and 1e6 triangles, the same
# contacts; docs/performance.md).
add_executable(wetdem_bench_mesh mesh_size.cpp)
target_link_libraries(wetdem_bench_mesh PRIVATE wetdem_core wetdem_warnings)
