# A project outside fluidize that uses the installed package (tests/install/install_test.sh).
cmake_minimum_required(VERSION 3.25)
project(fluidize_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(fluidize 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE fluidize::analytic fluidize::coupling)
