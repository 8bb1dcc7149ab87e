# Tests of the pfv module.
fluidize_add_test(pfv_tests
  SOURCES test_pfv.cpp test_pfv_walls.cpp test_tessellation.cpp test_ghost_band.cpp test_mixed_precision.cpp
  LIBS fluidize_pfv fluidize_io fluidize_core
  LABELS "pfv;unit")
fluidize_add_test(pfv_verification_tests
  SOURCES test_pfv_analytic.cpp test_pfv_walls_analytic.cpp
  LIBS fluidize_pfv fluidize_analytic fluidize_measure fluidize_io fluidize_core
  LABELS "pfv;verification")
# Smoke run of the permeability study (1000-sphere packing): K, band error map, VTK.
add_test(NAME pfv_permeability_demo_smoke
  COMMAND ${CMAKE_COMMAND} -E env FLUIDIZE_SMOKE=1 FLUIDIZE_BIN=$<TARGET_FILE:fluidize>
          ${PROJECT_SOURCE_DIR}/studies/permeability/demo ${PROJECT_BINARY_DIR}/smoke/permeability)
set_tests_properties(pfv_permeability_demo_smoke PROPERTIES LABELS "pfv;smoke" TIMEOUT 300)
# The remesh's factorization and orderings (factor.cpp, ordering.cpp) against CHOLMOD's.
fluidize_add_test(pfv_remesh_cost_tests
  SOURCES test_remesh_cost.cpp
  LIBS fluidize_pfv fluidize_core ${FLUIDIZE_CHOLMOD_LIB}
  LABELS "pfv;unit")
target_include_directories(pfv_remesh_cost_tests SYSTEM PRIVATE ${FLUIDIZE_CHOLMOD_INCLUDE})
