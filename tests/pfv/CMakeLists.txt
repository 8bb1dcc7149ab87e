# Tests of the pfv module.
fluidize_add_test(pfv_tests
  SOURCES test_pfv.cpp
  LIBS fluidize_pfv fluidize_core
  LABELS "pfv;unit")
fluidize_add_test(pfv_verification_tests
  SOURCES test_pfv_analytic.cpp
  LIBS fluidize_pfv fluidize_analytic fluidize_core
  LABELS "pfv;verification")
