// libFuzzer targets: the fluidize v1 packing reader (fuzz_packing) and, compiled with
// -DFUZZ_XYZR, the YADE `x y z r` reader (fuzz_xyzr), on a file holding the input. Any input
// must end in a validated packing or an InputError.
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "io/packing_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/fluidize_fuzz_packing_" + std::to_string(getpid());
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
#ifdef FUZZ_XYZR
    (void)fluidize::io::read_xyzr_text(path, 'z', 0.2, 0.1);
#else
    (void)fluidize::io::read_packing(path);
#endif
  } catch (const fluidize::InputError&) {
  }
  return 0;
}
