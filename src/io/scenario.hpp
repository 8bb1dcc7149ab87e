// Scenario files: TOML read once against a Schema (core/params.hpp) and validated as a whole
// before any work. An unknown key, a wrong type, an out-of-range value or a missing required key
// throws InputError "<file>: <key> = <value>: <rule>". Absent keys take their documented default.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "core/params.hpp"

namespace fluidize::io {

class Scenario {
 public:
  /// Parses and validates `path` against `schema`.
  Scenario(const std::filesystem::path& path, const Schema& schema);
  /// Same from text (`name` stands for the file in messages).
  static Scenario from_string(const std::string& text, const std::string& name, const Schema& schema);

  [[nodiscard]] double real(const std::string& key) const;
  [[nodiscard]] long long integer(const std::string& key) const;
  [[nodiscard]] bool flag(const std::string& key) const;
  [[nodiscard]] std::string str(const std::string& key) const;
  [[nodiscard]] std::vector<double> reals(const std::string& key) const;
  /// True when the file sets `key` (false when it takes the default).
  [[nodiscard]] bool given(const std::string& key) const;
  [[nodiscard]] const std::string& file() const { return file_; }
  /// Folder of the file, to resolve relative paths written in it.
  [[nodiscard]] std::filesystem::path dir() const { return dir_; }
  /// Error for a rule that involves several keys, in the standard form.
  [[nodiscard]] InputError error(const std::string& key, const std::string& rule) const;

 private:
  using Value = std::variant<double, long long, bool, std::string, std::vector<double>>;
  Scenario() = default;
  void load(const std::string& text, const std::string& name, const Schema& schema);
  const ParamSpec& spec(const std::string& key) const;
  std::string value_text(const std::string& key) const;

  std::string file_;
  std::filesystem::path dir_;
  std::map<std::string, ParamSpec> specs_;
  std::map<std::string, Value> values_;
  std::map<std::string, bool> given_;
};

}  // namespace fluidize::io
