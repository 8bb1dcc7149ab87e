# DEM module: spheres, Cundall-Strack contact law, neighbour search, boundaries, integrator,
# deposition protocol. Knows nothing of fluid.
add_library(fluidize_dem
  system.cpp
)
target_link_libraries(fluidize_dem PUBLIC fluidize_core PRIVATE OpenMP::OpenMP_CXX fluidize_warnings)
