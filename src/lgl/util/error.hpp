// Error types shared by all layers: bad user input (exit code 2) vs. internal failure.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace lgl {

/// Bad input from a user: a malformed file, formula, config, JSON field or state. The message names
/// what and where (e.g. "scene.json: cars[2].v: expected a number"). The CLI exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A failed read or write of the machine's, not of the input (a full disk, too many open files): named like
/// "out/trace.csv: cannot write: No space left on device". The CLI exits with code 1, as an error, not as an
/// internal one.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How readers name a field in messages: "<where>.<key>", or "<key>" when `where` is empty (the reader of a
/// whole file, whose caller names the file: "<file>: <key>: ...").
inline std::string key_path(std::string_view where, std::string_view key) {
  return where.empty() ? std::string(key) : std::string(where) + "." + std::string(key);
}

/// "<where>: <message>", or `message` alone when `where` is empty (see key_path).
inline std::string located(std::string_view where, std::string_view message) {
  return where.empty() ? std::string(message) : std::string(where) + ": " + std::string(message);
}

}  // namespace lgl
