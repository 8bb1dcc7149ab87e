# Tests of the dem module: closed forms of the contact law, invariants, smoke deposition.
fluidize_add_test(dem_tests SOURCES test_contact.cpp test_system.cpp
                  LIBS fluidize_dem fluidize_io fluidize_measure LABELS "unit;dem")

# The verb end to end on the smoke scenario; VTK files read back by VTK's XMLPolyDataReader.
add_test(NAME dem_deposit_cli
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_deposit_cli.py
                 $<TARGET_FILE:fluidize> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deposit_cli)
set_tests_properties(dem_deposit_cli PROPERTIES LABELS "dem;smoke" TIMEOUT 120)
