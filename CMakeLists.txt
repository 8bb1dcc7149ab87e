cmake_minimum_required(VERSION 3.25)
project(fluidize VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FLUIDIZE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLUIDIZE_BUILD_BENCH "Build the Google Benchmark programs" ON)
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

# Modules, in dependency order (DESIGN.md "Architecture").
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/analytic)
add_subdirectory(src/dem)
add_subdirectory(src/pfv)
add_subdirectory(src/measure)
add_subdirectory(src/coupling)
add_subdirectory(app)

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
