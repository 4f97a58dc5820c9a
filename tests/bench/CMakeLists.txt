# tests/bench: Google Benchmark binaries (not ctest tests).
find_package(benchmark REQUIRED)
add_executable(ercs-bench-sim sim_bench.cc)
target_link_libraries(ercs-bench-sim PRIVATE ercs_worker benchmark::benchmark)
