# `cmake --install` into a temporary prefix, then: the installed CLI's --version is the project's,
# its figure scripts are found beside the installed binary (also after moving the prefix), and a
# small C++ project builds against the installed CMake package with find_package(fluidize).
add_test(NAME install.package
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work ${PROJECT_VERSION})
set_tests_properties(install.package PROPERTIES LABELS "unit;install" TIMEOUT 600)
