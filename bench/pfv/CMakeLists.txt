# Benchmarks of the pfv module. The CLI twin is `fluidize bench pfv PACKING --json`.
add_executable(bench_pfv bench_pfv.cpp)
target_link_libraries(bench_pfv PRIVATE fluidize_pfv fluidize_io fluidize_core benchmark::benchmark
                      fluidize_warnings)
target_include_directories(bench_pfv PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_pfv PRIVATE FLUIDIZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
