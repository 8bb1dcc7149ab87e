# Tests of the analytic module: closed forms, limits, invariants, thresholds, 3D disc, CLI.
fluidize_add_test(test_analytic
  SOURCES test_band.cpp test_regime.cpp test_disc.cpp
  LIBS fluidize_analytic
  LABELS analytic unit)
fluidize_add_test(test_analytic_cli
  SOURCES test_cli.cpp
  LIBS fluidize_core nlohmann_json::nlohmann_json
  LABELS analytic cli)
add_dependencies(test_analytic_cli fluidize)
add_test(NAME analytic_demo_smoke
  COMMAND ${CMAKE_COMMAND} -E env FLUIDIZE_BIN=$<TARGET_FILE:fluidize> FLUIDIZE_SMOKE=1
          ${PROJECT_SOURCE_DIR}/studies/analytic/demo ${CMAKE_CURRENT_BINARY_DIR}/demo_smoke)
set_tests_properties(analytic_demo_smoke PROPERTIES LABELS "analytic;smoke" TIMEOUT 120)
