fluidize_add_test(coupling_tests
  SOURCES test_measure.cpp test_dimensionless.cpp test_schedule.cpp test_config.cpp test_loop.cpp test_tables.cpp
  LIBS fluidize_coupling fluidize_measure LABELS "unit;coupling")
fluidize_add_test(coupling_smoke_tests
  SOURCES test_smoke.cpp
  LIBS fluidize_coupling fluidize_io LABELS "smoke;coupling")

# The study smoke run through the command line, and its bad-input path (exit status 2, message
# naming the file).
add_test(NAME inject_cli_smoke
  COMMAND fluidize inject ${PROJECT_SOURCE_DIR}/studies/inject/smoke.toml
          --out ${PROJECT_BINARY_DIR}/tests/coupling/out/cli_smoke --force --quiet --json)
set_tests_properties(inject_cli_smoke PROPERTIES LABELS "smoke;coupling"
  PASS_REGULAR_EXPRESSION "\"peak_p_star\"")
add_test(NAME inject_cli_bad_input
  COMMAND fluidize inject ${PROJECT_SOURCE_DIR}/studies/inject/no_such.toml --out ${PROJECT_BINARY_DIR}/tests/coupling/out/bad)
set_tests_properties(inject_cli_bad_input PROPERTIES LABELS "unit;coupling"
  PASS_REGULAR_EXPRESSION "no_such.toml: scenario = .*must be a readable TOML file")

# Smoke variant of the experiment study (walled box, disc orifice, three flow rates): the run
# script checks every inlet pressure finite and positive, the mass balance and the walls.
add_test(NAME experiment_smoke
  COMMAND ${CMAKE_COMMAND} -E env FLUIDIZE_BIN=$<TARGET_FILE:fluidize>
          ${PROJECT_SOURCE_DIR}/studies/experiment/run ${PROJECT_BINARY_DIR}/smoke/experiment smoke)
set_tests_properties(experiment_smoke PROPERTIES LABELS "smoke;coupling" TIMEOUT 300)
