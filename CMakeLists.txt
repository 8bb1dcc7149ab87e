cmake_minimum_required(VERSION 3.25)
project(fluidize VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLUIDIZE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLUIDIZE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FLUIDIZE_BUILD_PYTHON "Build the Python module fluidize (pybind11) when pybind11 is found" ON)
option(FLUIDIZE_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)

# One warning set for every target of the project.
add_library(fluidize_warnings INTERFACE)
target_compile_options(fluidize_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wunused
                       -Woverloaded-virtual -Wconversion -Wno-sign-conversion
                       -Wno-restrict)  # GCC 12 false positives in <string>
if(FLUIDIZE_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(OpenMP REQUIRED)

# The version, from project(VERSION) above only: core/version.hpp (generated).
configure_file(src/core/version.hpp.in ${PROJECT_BINARY_DIR}/generated/core/version.hpp @ONLY)

# Modules, in dependency order (DESIGN.md "Architecture").
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/analytic)
add_subdirectory(src/dem)
add_subdirectory(src/pfv)
add_subdirectory(src/measure)
add_subdirectory(src/coupling)
add_subdirectory(app)

# The Python module, for Debian's interpreter (not a pyenv python3 on PATH). Its tests are
# registered in python/, so testing is enabled before.
if(FLUIDIZE_BUILD_TESTS)
  enable_testing()
endif()
if(FLUIDIZE_BUILD_PYTHON)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the module and its tests")
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET HINTS /usr/lib/cmake/pybind11)
  if(pybind11_FOUND AND Python_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "fluidize: pybind11 not found, no Python module (Debian: pybind11-dev python3-pybind11)")
  endif()
endif()

# --- install: libraries, headers, CMake package, CLI (app/), plot scripts, docs ---------------
# Under the prefix P (default /usr/local; Debian's packages use /usr):
#   P/bin/fluidize, P/lib/<multiarch>/libfluidize_*.a, P/include/fluidize/<module>/*.hpp,
#   P/lib/<multiarch>/cmake/fluidize/ (find_package(fluidize): targets fluidize::<module>),
#   P/share/fluidize/tools/plot/*.py (found by the CLI relative to its own binary),
#   P/share/doc/fluidize/ (README, LICENSE, CHANGELOG).
set(FLUIDIZE_MODULES core io analytic dem pfv measure coupling)
set(FLUIDIZE_LIBRARIES)
foreach(m ${FLUIDIZE_MODULES})
  set_target_properties(fluidize_${m} PROPERTIES EXPORT_NAME ${m})
  list(APPEND FLUIDIZE_LIBRARIES fluidize_${m})
endforeach()
# Static, position-independent: the Python module (a shared object) links them.
set_target_properties(${FLUIDIZE_LIBRARIES} PROPERTIES POSITION_INDEPENDENT_CODE ON)
set_target_properties(fluidize_warnings PROPERTIES EXPORT_NAME warnings)
set(FLUIDIZE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/fluidize)
install(TARGETS ${FLUIDIZE_LIBRARIES} fluidize_warnings EXPORT fluidizeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fluidize)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fluidize
        FILES_MATCHING PATTERN "*.hpp")
install(FILES ${PROJECT_BINARY_DIR}/generated/core/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fluidize/core)
install(EXPORT fluidizeTargets NAMESPACE fluidize:: DESTINATION ${FLUIDIZE_CMAKE_DIR})
configure_package_config_file(cmake/fluidizeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/generated/fluidizeConfig.cmake INSTALL_DESTINATION ${FLUIDIZE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/generated/fluidizeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/generated/fluidizeConfig.cmake
              ${PROJECT_BINARY_DIR}/generated/fluidizeConfigVersion.cmake
        DESTINATION ${FLUIDIZE_CMAKE_DIR})
install(FILES LICENSE README.md CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(FLUIDIZE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(FLUIDIZE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
