add_library(fluidize_analytic
  band.cpp
  special.cpp
)
target_link_libraries(fluidize_analytic PUBLIC fluidize_core PRIVATE fluidize_warnings)
