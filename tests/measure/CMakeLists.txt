# Tests of the measure module: closed forms (stress moments, lattices), the statics of settled
# layers (DEM) under their weight and under a uniform flux (PFV), synthetic maps of the reading.
fluidize_add_test(measure_tests
  SOURCES test_fields.cpp test_reading.cpp
  LIBS fluidize_measure fluidize_dem fluidize_pfv fluidize_io fluidize_core
  LABELS "unit;measure")
