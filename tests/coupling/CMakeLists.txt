fluidize_add_test(coupling_tests
  SOURCES test_measure.cpp test_dimensionless.cpp test_schedule.cpp test_config.cpp test_loop.cpp
  LIBS fluidize_coupling fluidize_measure LABELS "unit;coupling")
