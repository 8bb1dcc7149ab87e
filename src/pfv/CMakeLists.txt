add_library(fluidize_pfv
  placeholder.cpp
)
target_link_libraries(fluidize_pfv PUBLIC fluidize_core PRIVATE fluidize_warnings)
