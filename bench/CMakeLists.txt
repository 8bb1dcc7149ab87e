# Benchmarks: Google Benchmark programs and peer scripts. Not tests: nothing here asserts a time.
add_subdirectory(analytic)
add_subdirectory(dem)
add_subdirectory(pfv)
