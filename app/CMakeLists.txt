# The `fluidize` command line: one short file per verb family over the library.
# The verbs as a library (fluidize_verbs), linked by the executable and by the Python module.
add_library(fluidize_verbs STATIC
  cli.cpp
  plot.cpp
  analytic_verbs.cpp
  deposit_verb.cpp
  bench_dem_verb.cpp
  permeability_verb.cpp
  bench_pfv_verb.cpp
  bench_measure_verb.cpp
  inject_verb.cpp
  measure_verb.cpp
  columns_verb.cpp
)
target_link_libraries(fluidize_verbs PUBLIC
  fluidize_core fluidize_io fluidize_analytic fluidize_dem fluidize_pfv fluidize_measure
  fluidize_coupling
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt PRIVATE fluidize_warnings)
target_include_directories(fluidize_verbs PUBLIC ${PROJECT_SOURCE_DIR})
set_target_properties(fluidize_verbs PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_executable(fluidize main.cpp)
target_link_libraries(fluidize PRIVATE fluidize_verbs fluidize_warnings)
set_target_properties(fluidize PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The plot scripts: <exe dir>/../share/fluidize/tools/plot first (installed), then this source tree.
set_source_files_properties(plot.cpp PROPERTIES COMPILE_DEFINITIONS FLUIDIZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS fluidize RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/plot/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fluidize/tools/plot
        FILES_MATCHING PATTERN "*.py")
