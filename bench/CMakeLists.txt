# Google Benchmark programs. Speed is measured here, never asserted in tests.
add_executable(bench_geometry bench_geometry.cpp)
target_link_libraries(bench_geometry PRIVATE bullseye_core benchmark::benchmark benchmark::benchmark_main)
bullseye_set_warnings(bench_geometry)

add_executable(bench_env bench_env.cpp)
target_link_libraries(bench_env PRIVATE bullseye_core benchmark::benchmark benchmark::benchmark_main)
bullseye_set_warnings(bench_env)
