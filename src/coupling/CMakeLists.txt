add_library(fluidize_coupling
  config.cpp
  dimensionless.cpp
  loop.cpp
  records.cpp
  schedule.cpp
)
target_link_libraries(fluidize_coupling
  PUBLIC fluidize_core fluidize_io fluidize_measure
  PRIVATE fluidize_warnings)
