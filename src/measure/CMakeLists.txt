add_library(fluidize_measure
  band_compare.cpp
  bed.cpp
)
target_link_libraries(fluidize_measure PUBLIC fluidize_core fluidize_analytic PRIVATE fluidize_warnings)
