# Benchmarks of the dem module. Not tests: nothing here asserts a time.
# dem_snapshot_bench: the DEM alone on a level snapshot of a coupled run (issue 14).
add_executable(dem_snapshot_bench snapshot_dem.cpp)
target_link_libraries(dem_snapshot_bench PRIVATE fluidize_coupling fluidize_io fluidize_dem fluidize_warnings)
