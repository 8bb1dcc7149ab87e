// Prints the merged values of every key of the inject schema for each scenario file given, as
// read by io::Scenario at commit e6fd6fd (before issue 10), in JSON:
//   {"defaults": {key: value}, "scenarios": {file name: {key: value where it differs from the default}}}
// Strings are the text written in the file (paths unresolved, relative to the file's folder).
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "coupling/config.hpp"
#include "io/scenario.hpp"

using namespace fluidize;

nlohmann::json value(const io::Scenario& s, const ParamSpec& p) {
  switch (p.kind) {
    case ParamSpec::Kind::Real: return s.real(p.key);
    case ParamSpec::Kind::Integer: return s.integer(p.key);
    case ParamSpec::Kind::Boolean: return s.flag(p.key);
    case ParamSpec::Kind::String: return s.str(p.key);
    case ParamSpec::Kind::RealArray: return s.reals(p.key);
  }
  return nullptr;
}

int main(int argc, char** argv) {
  const Schema& schema = coupling::inject_schema();
  nlohmann::json defaults, scenarios;
  // defaults: a file with only a packing (packing.file = "" is the default; both read the same)
  const auto d = io::Scenario::from_string("", "defaults", schema);
  for (const auto& sec : schema)
    for (const auto& p : sec.params) defaults[p.key] = value(d, p);
  for (int i = 1; i < argc; ++i) {
    const io::Scenario s(argv[i], schema);
    (void)coupling::read_inject_config(s);  // the file was valid for the old code
    nlohmann::json diff = nlohmann::json::object();
    for (const auto& sec : schema)
      for (const auto& p : sec.params)
        if (value(s, p) != defaults[p.key]) diff[p.key] = value(s, p);
    scenarios[std::filesystem::path(argv[i]).filename().string()] = diff;
  }
  nlohmann::json out;
  out["defaults"] = defaults;
  out["scenarios"] = scenarios;
  std::cout << out.dump(1) << "\n";
}
