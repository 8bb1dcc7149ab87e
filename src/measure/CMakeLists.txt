# measure: the paper's reading of a run (per-particle porosity and effective stress, coarse-grained
# maps, fluidized zone, cavity height, regimes) over snapshots; power cells come from pfv's
# tessellation.hpp (plain arrays; CGAL stays inside pfv).
add_library(fluidize_measure
  band_compare.cpp
  bed.cpp
  coarse.cpp
  level.cpp
  particles.cpp
  reading.cpp
)
# glibc's vector math library (libmvec, part of libc6 on Debian 12: glibc 2.36) for the erf of the
# coarse-graining weights; without it the maps use std::erf (the same maps within 2 ulp of erf)
include(CheckCXXSourceCompiles)
find_library(FLUIDIZE_MVEC_LIB mvec)
set(CMAKE_REQUIRED_LIBRARIES ${FLUIDIZE_MVEC_LIB})
check_cxx_source_compiles("#include <immintrin.h>
extern \"C\" __m128d _ZGVbN2v_erf(__m128d);
int main() { return static_cast<int>(_mm_cvtsd_f64(_ZGVbN2v_erf(_mm_set1_pd(0.5)))); }" FLUIDIZE_HAVE_MVEC)
unset(CMAKE_REQUIRED_LIBRARIES)
target_link_libraries(fluidize_measure PUBLIC fluidize_core fluidize_analytic fluidize_io fluidize_pfv PRIVATE OpenMP::OpenMP_CXX fluidize_warnings)
if(FLUIDIZE_HAVE_MVEC)
  target_compile_definitions(fluidize_measure PRIVATE FLUIDIZE_HAVE_MVEC=1)
  target_link_libraries(fluidize_measure PRIVATE ${FLUIDIZE_MVEC_LIB})
endif()
