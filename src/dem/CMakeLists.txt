# DEM module: spheres, Cundall-Strack contact law, neighbour search, boundaries, integrator,
# deposition protocol and their scenario tables. Knows nothing of fluid, files or measurements.
add_library(fluidize_dem
  system.cpp
  params.cpp
  deposit.cpp
  deposit_scenario.cpp
)
target_link_libraries(fluidize_dem PUBLIC fluidize_core PRIVATE fluidize_warnings)
