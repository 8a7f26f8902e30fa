# Google Benchmark programs: `make bench` runs build/bin/lockworm-bench.
# Results and how to read them: docs/performance.md.
find_package(benchmark REQUIRED)

add_executable(lockworm-bench physics_bench.cpp neural_bench.cpp growth_bench.cpp scene_bench.cpp table_bench.cpp)
target_link_libraries(lockworm-bench PRIVATE lockworm_run lockworm_engine lockworm_physics lockworm_neural
                      benchmark::benchmark lockworm_warnings)
