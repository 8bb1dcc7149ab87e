add_library(fluidize_analytic
  placeholder.cpp
)
target_link_libraries(fluidize_analytic PUBLIC fluidize_core PRIVATE fluidize_warnings)
