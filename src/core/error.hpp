// Error types shared by every module.
//
// InputError is the one error a user can cause: a bad option, key or file. Front ends catch it,
// print its message (which names the file or option, the key, the value and the accepted range)
// and exit with status 2 before any output is written.
#pragma once

#include <stdexcept>
#include <string>

namespace fluidize {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  /// The standard message "<where>: <key> = <value>: <rule>" with its parts kept (bad_input).
  InputError(const std::string& where, const std::string& key, const std::string& value,
             const std::string& rule);
  /// The parts of the message; empty when the error was made from a message alone.
  [[nodiscard]] const std::string& where() const { return where_; }
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] const std::string& value() const { return value_; }
  [[nodiscard]] const std::string& rule() const { return rule_; }

 private:
  std::string where_, key_, value_, rule_;
};

/// Builds the project's standard bad-input message:
///   "<where>: <key> = <value>: <rule>"
/// where `where` is a file name or "option", `rule` the accepted range ("must be in (0, 1]").
[[nodiscard]] InputError bad_input(const std::string& where, const std::string& key,
                                   const std::string& value, const std::string& rule);

/// `text` itself when at most `max_chars` long, else its first `max_chars` characters followed by
/// "... (N characters)": the form of a quoted value in a message.
[[nodiscard]] std::string cut_text(const std::string& text, std::size_t max_chars = 120);
/// Shortest text that reads back to the same double ("0.2", "1e-10", "2230", "inf"): the form of
/// every number in a message.
[[nodiscard]] std::string format_number(double v);

/// Exit status of every front end for bad input.
inline constexpr int kExitBadInput = 2;

}  // namespace fluidize
