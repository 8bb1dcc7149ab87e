# Tests of the measure module: closed forms (stress moments, lattices), the statics of settled
# layers (DEM) under their weight and under a uniform flux (PFV), synthetic maps of the reading.
fluidize_add_test(measure_tests
  SOURCES test_fields.cpp test_reading.cpp
  LIBS fluidize_measure fluidize_dem fluidize_pfv fluidize_io fluidize_core
  LABELS "unit;measure")

# The verb end to end on the smoke injection run: same measures as inject's level ends, the
# outputs read back (VTK, tools/plot/snapshot.py), the figures, and every bad input (exit 2).
add_test(NAME measure_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_measure_cli.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/measure_cli)
set_tests_properties(measure_cli PROPERTIES LABELS "measure;smoke" TIMEOUT 300)
