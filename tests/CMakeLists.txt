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
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(analytic)
add_subdirectory(dem)
add_subdirectory(pfv)
add_subdirectory(coupling)
add_subdirectory(cli)
