add_library(fluidize_analytic
  band.cpp
  special.cpp
  regime.cpp
  disc.cpp
)
target_link_libraries(fluidize_analytic PUBLIC fluidize_core PRIVATE fluidize_warnings)
