find_package(ZLIB REQUIRED)  # crc32 of the checkpoints (Debian zlib1g-dev)
find_package(Threads REQUIRED)  # CheckpointWriter's thread
add_library(fluidize_io
  atomic_file.cpp
  checkpoint.cpp
  columns.cpp
  csv.cpp
  packing_file.cpp
  scenario.cpp
  snapshot.cpp
  vtk.cpp
)
target_link_libraries(fluidize_io
  PUBLIC fluidize_core nlohmann_json::nlohmann_json
  PRIVATE tomlplusplus::tomlplusplus ZLIB::ZLIB Threads::Threads fluidize_warnings)
