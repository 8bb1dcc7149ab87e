add_library(fluidize_coupling
  adapters.cpp
  config.cpp
  dimensionless.cpp
  inject_run.cpp
  loop.cpp
  records.cpp
  run_measures.cpp
  schedule.cpp
  session.cpp
)
target_link_libraries(fluidize_coupling
  PUBLIC fluidize_core fluidize_io fluidize_measure fluidize_dem fluidize_pfv fluidize_analytic
  PRIVATE fluidize_warnings)
