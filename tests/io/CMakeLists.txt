fluidize_add_test(io_tests SOURCES test_scenario.cpp test_packing_file.cpp test_csv_vtk.cpp test_snapshot.cpp
                          test_columns.cpp test_checkpoint.cpp
                  LIBS fluidize_io LABELS "unit;io")
