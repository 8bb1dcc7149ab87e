# The Python module `fluidize` (pybind11, Debian pybind11-dev / python3-pybind11), built for
# Debian's /usr/bin/python3 (FLUIDIZE_PYTHON), with its pytest suite (python3-pytest) in ctest.
# The build tree's module is build/python/fluidize.cpython-*.so (PYTHONPATH=build/python).
# Without pybind11's link-time optimization: the bindings only call into the library (the hot
# loops are in the static libraries, compiled as usual), and LTO of the module took minutes of
# each build and of CI (a serial 11-job LTRANS link).
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(fluidize_python MODULE module.cpp)
set_target_properties(fluidize_python PROPERTIES OUTPUT_NAME fluidize
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(fluidize_python PRIVATE fluidize_verbs)
# pybind11's own headers use old-style casts; the project's warning set is not applied here.

# Installed where Debian's python3 finds it: <prefix>/lib/python3/dist-packages for /usr,
# <prefix>/lib/python3.X/dist-packages otherwise (/usr/local is on Debian's sys.path).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_py_dir lib/python3/dist-packages)
else()
  set(_py_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
set(FLUIDIZE_PYTHON_INSTALL_DIR ${_py_dir} CACHE STRING "Python module folder, relative to the prefix")
install(TARGETS fluidize_python LIBRARY DESTINATION ${FLUIDIZE_PYTHON_INSTALL_DIR})

if(FLUIDIZE_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest)
  set_tests_properties(python.pytest PROPERTIES LABELS "unit;python" TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FLUIDIZE_EXE=$<TARGET_FILE:fluidize>;FLUIDIZE_SOURCE_DIR=${PROJECT_SOURCE_DIR};FLUIDIZE_PYTHON=${Python_EXECUTABLE}")
endif()

# docs/python.md's worked example, run as written (DESIGN: literate examples CI executes).
if(FLUIDIZE_BUILD_TESTS)
  add_test(NAME docs.python
           COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_doc_example.py
                   ${PROJECT_SOURCE_DIR}/docs/python.md ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.python PROPERTIES LABELS "smoke;python" TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;FLUIDIZE_PYTHON=${Python_EXECUTABLE}")
endif()
