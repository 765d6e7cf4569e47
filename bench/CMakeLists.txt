# Google Benchmark programs. Speed is measured here, never asserted in tests.
add_executable(bench_geometry bench_geometry.cpp)
target_link_libraries(bench_geometry PRIVATE bullseye_core benchmark::benchmark benchmark::benchmark_main)
bullseye_set_warnings(bench_geometry)

add_executable(bench_env bench_env.cpp)
target_link_libraries(bench_env PRIVATE bullseye_core benchmark::benchmark benchmark::benchmark_main)
bullseye_set_warnings(bench_env)

add_executable(bench_evaluation bench_evaluation.cpp)
target_link_libraries(bench_evaluation PRIVATE bullseye_pipeline benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(bench_evaluation PRIVATE BULLSEYE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
bullseye_set_warnings(bench_evaluation)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE bullseye_pipeline bullseye_render benchmark::benchmark benchmark::benchmark_main)
bullseye_set_warnings(bench_render)

add_executable(bench_ingest bench_ingest.cpp)
target_link_libraries(bench_ingest PRIVATE bullseye_pipeline benchmark::benchmark benchmark::benchmark_main)
bullseye_set_warnings(bench_ingest)
