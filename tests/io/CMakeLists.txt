fluidize_add_test(io_tests SOURCES test_scenario.cpp test_packing_file.cpp test_csv_vtk.cpp test_snapshot.cpp
                          test_columns.cpp test_checkpoint.cpp
                  LIBS fluidize_io LABELS "unit;io")
# tests/io/fuzz_cases/ through every reader (the deposit and inject rules need their modules)
fluidize_add_test(fuzz_case_tests SOURCES test_fuzz_cases.cpp
                  LIBS fluidize_io fluidize_dem fluidize_coupling LABELS "unit;io;fuzz")
