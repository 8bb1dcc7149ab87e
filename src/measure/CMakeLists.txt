# measure: the paper's reading of a run (per-particle porosity and effective stress, coarse-grained
# maps, fluidized zone, cavity height, regimes) over snapshots; power cells come from pfv's
# tessellation.hpp (plain arrays; CGAL stays inside pfv).
add_library(fluidize_measure
  band_compare.cpp
  bed.cpp
  coarse.cpp
  level.cpp
  particles.cpp
  reading.cpp
)
target_link_libraries(fluidize_measure PUBLIC fluidize_core fluidize_analytic fluidize_io fluidize_pfv PRIVATE OpenMP::OpenMP_CXX fluidize_warnings)
