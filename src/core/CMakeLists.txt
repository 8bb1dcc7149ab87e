find_package(Threads REQUIRED)  # ThreadTeam (team.cpp)
add_library(fluidize_core
  team.cpp
  error.cpp
  params.cpp
  run.cpp
  progress.cpp
)
target_include_directories(fluidize_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>  # core/version.hpp
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fluidize>)
target_link_libraries(fluidize_core PUBLIC fmt::fmt Threads::Threads PRIVATE fluidize_warnings)
