# pfv: pore-scale finite-volume flow on the regular triangulation. The only module that includes
# CGAL (triangulation.cpp) and CHOLMOD + METIS (solver.cpp); its public headers are flow.hpp,
# tessellation.hpp (power cells), params.hpp (its parameter tables) and types.hpp (the plain types
# those share with the internal files). analytic gives the Kozeny-Carman comparison of
# measure_permeability.
find_package(CGAL 5.5 REQUIRED)
find_library(FLUIDIZE_CHOLMOD_LIB cholmod REQUIRED)
find_path(FLUIDIZE_CHOLMOD_INCLUDE cholmod.h PATHS /usr/include/suitesparse REQUIRED)
# METIS (Debian libmetis-dev) orders the pore graph for CHOLMOD (solver.cpp)
find_library(FLUIDIZE_METIS_LIB metis REQUIRED)
find_path(FLUIDIZE_METIS_INCLUDE metis.h REQUIRED)
# BLAS/LAPACK (Debian's OpenBLAS behind libblas.so.3/liblapack.so.3, as CHOLMOD's) for the
# supernodal numeric factorization (factor.cpp)
find_library(FLUIDIZE_BLAS_LIB blas REQUIRED)
find_library(FLUIDIZE_LAPACK_LIB lapack REQUIRED)

add_library(fluidize_pfv
  flow.cpp
  params.cpp
  geometry.cpp
  factor.cpp
  ordering.cpp
  solver.cpp
  tessellation.cpp
  triangulation.cpp
)
target_include_directories(fluidize_pfv PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
target_include_directories(fluidize_pfv SYSTEM PRIVATE ${FLUIDIZE_CHOLMOD_INCLUDE} ${FLUIDIZE_METIS_INCLUDE})
target_link_libraries(fluidize_pfv
  PUBLIC fluidize_core
  PRIVATE fluidize_analytic CGAL::CGAL ${FLUIDIZE_CHOLMOD_LIB} ${FLUIDIZE_METIS_LIB} ${FLUIDIZE_LAPACK_LIB} ${FLUIDIZE_BLAS_LIB} OpenMP::OpenMP_CXX fluidize_warnings)
# CGAL headers trip the project's strict warnings; keep them quiet in that one file.
set_source_files_properties(triangulation.cpp PROPERTIES COMPILE_OPTIONS
  "-Wno-conversion;-Wno-old-style-cast;-Wno-shadow;-Wno-cast-align;-Wno-pedantic")
# geometry.cpp's batched arc tangents (atan2_batch) are selects that GCC only vectorizes when no
# floating-point operation is assumed to trap; the flag changes no value.
set_source_files_properties(geometry.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
