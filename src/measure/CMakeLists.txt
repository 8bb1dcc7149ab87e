add_library(fluidize_measure
  bed.cpp
)
target_link_libraries(fluidize_measure PUBLIC fluidize_core PRIVATE fluidize_warnings)
