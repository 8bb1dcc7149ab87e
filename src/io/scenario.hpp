// Scenario files: TOML read once against a Schema (core/params.hpp) and validated as a whole
// before any work.
//
// Composition. A file may start with `extends = "other.toml"` (relative to the file that writes
// it): the other file is read first and this file's keys override its keys, key by key (an array
// is replaced whole). Chains may have any depth; a file met twice in one chain is refused (a
// cycle). Then the `--set section.key=value` overrides are applied in order; the value is TOML
// (`2e-2`, `true`, `"disc"`, `[1e-4, 2e-4]`), and text that is not a TOML value is taken as a
// string (`--set injection.shape=disc`).
//
// Validation runs on the merged scenario. An unknown key (with the nearest accepted key
// suggested), a wrong type, an out-of-range value or a missing required key throws
// InputError "<origin>: <key> = <value>: <rule>", <origin> being the file that set the key or
// `--set`. Absent keys take their documented default. A path key (ParamSpec::path) is resolved
// against the folder of the file that sets it (a `--set` path is taken as written).
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/params.hpp"

namespace fluidize::io {

namespace detail {
struct ScenarioLayer;  // one file or one --set, parsed (scenario.cpp)
}

class Scenario final : public ParamSource {
 public:
  /// Reads `path` (and the files it extends), applies `overrides` and validates against `schema`.
  Scenario(const std::filesystem::path& path, const Schema& schema,
           const std::vector<std::string>& overrides = {});
  /// Same from text (`name` stands for the file in messages; `extends` is relative to `dir`).
  static Scenario from_string(const std::string& text, const std::string& name, const Schema& schema,
                              const std::vector<std::string>& overrides = {},
                              const std::filesystem::path& dir = {});

  [[nodiscard]] const ParamValues& values() const override { return values_; }
  [[nodiscard]] double real(const std::string& key) const;
  [[nodiscard]] long long integer(const std::string& key) const;
  [[nodiscard]] bool flag(const std::string& key) const;
  [[nodiscard]] std::string str(const std::string& key) const;
  [[nodiscard]] std::vector<double> reals(const std::string& key) const;
  /// True when a file or `--set` sets `key` (false when it takes the default).
  [[nodiscard]] bool given(const std::string& key) const { return origin_.count(key) != 0; }
  /// True when no file of the chain and no --set gave any key (every key takes its default).
  [[nodiscard]] bool none_given() const { return origin_.empty(); }
  /// The file (or "--set") that set `key`; the scenario file itself for a default.
  [[nodiscard]] std::string origin(const std::string& key) const override;
  /// The scenario file, as named by the caller.
  [[nodiscard]] const std::string& file() const { return file_; }
  /// Every file read: the scenario file first, then the file it extends, and so on.
  [[nodiscard]] const std::vector<std::string>& files() const { return files_; }
  /// The `--set` strings, in order.
  [[nodiscard]] const std::vector<std::string>& overrides() const { return overrides_; }
  /// Error for a rule that involves several keys, in the standard form, naming origin(key).
  [[nodiscard]] InputError error(const std::string& key, const std::string& rule) const override;
  /// What summary.json records: {"files": [...], "set": [...], "values": {key: value, ...}}
  /// with every key of the schema.
  [[nodiscard]] nlohmann::json record() const;

 private:
  Scenario() = default;
  void load(const std::vector<detail::ScenarioLayer>& layers, const Schema& schema);
  const ParamSpec& spec(const std::string& key) const;

  std::string file_;
  std::vector<std::string> files_, overrides_;
  std::map<std::string, ParamSpec> specs_;
  ParamValues values_;
  std::map<std::string, std::string> origin_;  ///< key -> file or "--set", for given keys
};

/// Edit distance (insertions, deletions, substitutions and swaps of neighbours) between two keys.
std::size_t key_distance(const std::string& a, const std::string& b);

}  // namespace fluidize::io
