# Tests of the dem module: closed forms of the contact law, invariants, smoke deposition.
fluidize_add_test(dem_tests SOURCES test_contact.cpp test_system.cpp
                  LIBS fluidize_dem fluidize_io LABELS "unit;dem")
