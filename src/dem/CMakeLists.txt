# DEM module: spheres, Cundall-Strack contact law, neighbour search, boundaries, integrator,
# deposition protocol. Knows nothing of fluid. (io is used only to read scenario keys; measure
# for the layer height and porosity of the deposit summary.)
add_library(fluidize_dem
  system.cpp
  deposit.cpp
  deposit_scenario.cpp
)
target_link_libraries(fluidize_dem PUBLIC fluidize_core PRIVATE fluidize_io fluidize_measure OpenMP::OpenMP_CXX fluidize_warnings)
