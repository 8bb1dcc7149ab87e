fluidize_add_test(coupling_tests
  SOURCES test_measure.cpp test_dimensionless.cpp test_schedule.cpp test_config.cpp test_loop.cpp
  LIBS fluidize_coupling fluidize_measure LABELS "unit;coupling")
fluidize_add_test(coupling_smoke_tests
  SOURCES test_smoke.cpp
  LIBS fluidize_coupling LABELS "smoke;coupling")
