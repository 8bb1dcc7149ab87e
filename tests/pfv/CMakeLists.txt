# Tests of the pfv module.
fluidize_add_test(pfv_tests
  SOURCES test_pfv.cpp
  LIBS fluidize_pfv fluidize_core
  LABELS "pfv;unit")
