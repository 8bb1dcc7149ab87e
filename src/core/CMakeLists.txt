add_library(fluidize_core
  error.cpp
  params.cpp
  run.cpp
  progress.cpp
)
target_include_directories(fluidize_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fluidize_core PUBLIC fmt::fmt PRIVATE fluidize_warnings)
