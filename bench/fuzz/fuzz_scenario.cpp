// libFuzzer target: the scenario reader (TOML text -> validated values of the deposit schema).
// Any input must end in values or in an InputError; nothing else (crash, hang, other exception).
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "dem/deposit.hpp"
#include "io/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fluidize::Schema schema = fluidize::dem::deposit_schema();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto sc = fluidize::io::Scenario::from_string(text, "fuzz.toml", schema);
    (void)fluidize::dem::deposit_params(sc);  // the rules between keys too
    (void)sc.record().dump();
  } catch (const fluidize::InputError&) {
  }
  return 0;
}
