add_library(fluidize_dem
  placeholder.cpp
)
target_link_libraries(fluidize_dem PUBLIC fluidize_core PRIVATE fluidize_warnings)
