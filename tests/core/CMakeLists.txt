fluidize_add_test(core_tests SOURCES test_params.cpp test_vec3.cpp test_progress.cpp test_team.cpp LIBS fluidize_core LABELS "unit;core")
