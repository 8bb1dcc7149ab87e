# fluidize_add_test(<name> SOURCES ... LIBS ... [LABELS ...])
# One GoogleTest executable per module; every test is labelled with its module and "unit" unless
# LABELS says otherwise ("smoke" for the study smoke runs, "verification" for closed-form checks).
function(fluidize_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main fluidize_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    FLUIDIZE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FLUIDIZE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  # Tests are found by scanning the sources (TEST/TEST_F), so the label list can be set on each
  # one (gtest_discover_tests in CMake 3.25 drops all but the first label of a list).
  gtest_add_tests(TARGET ${name} SOURCES ${T_SOURCES} TEST_LIST found)
  set_tests_properties(${found} PROPERTIES LABELS "${T_LABELS}" TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(analytic)
add_subdirectory(dem)
add_subdirectory(pfv)
add_subdirectory(measure)
add_subdirectory(coupling)
add_subdirectory(cli)
add_subdirectory(studies)
add_subdirectory(install)
add_subdirectory(outputs)
