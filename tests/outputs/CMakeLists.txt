# The demo's VTK outputs read back with VTK's own readers (python3-vtk9): names, counts, encodings.
add_test(NAME outputs.demo_vtk
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_demo_vtk.py $<TARGET_FILE:fluidize>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/demo)
set_tests_properties(outputs.demo_vtk PROPERTIES LABELS "smoke;io" TIMEOUT 600)
