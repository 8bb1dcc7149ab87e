# The `fluidize` command line: one short file per verb family over the library.
add_executable(fluidize
  main.cpp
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
)
target_link_libraries(fluidize PRIVATE
  fluidize_core fluidize_io fluidize_analytic fluidize_dem fluidize_pfv fluidize_measure
  fluidize_coupling
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt fluidize_warnings)
target_include_directories(fluidize PRIVATE ${PROJECT_SOURCE_DIR})
set_target_properties(fluidize PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The plot scripts: <exe dir>/../share/fluidize/tools/plot first (installed), then this source tree.
set_source_files_properties(plot.cpp PROPERTIES COMPILE_DEFINITIONS FLUIDIZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS fluidize RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/plot/ DESTINATION share/fluidize/tools/plot
        FILES_MATCHING PATTERN "*.py")
