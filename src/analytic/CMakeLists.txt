add_library(fluidize_analytic
  band.cpp
  special.cpp
  regime.cpp
  disc.cpp
)
target_link_libraries(fluidize_analytic PUBLIC fluidize_core PRIVATE fluidize_warnings)
# Complex products and quotients inline (no Annex G NaN recovery; inputs are finite by design).
target_compile_options(fluidize_analytic PRIVATE -fcx-limited-range)
