# Benchmarks of the analytic module (Google Benchmark; timings are not tests).
add_executable(bench_analytic bench_analytic.cpp)
target_link_libraries(bench_analytic PRIVATE fluidize_analytic benchmark::benchmark fluidize_warnings)
target_include_directories(bench_analytic PRIVATE ${PROJECT_SOURCE_DIR})
