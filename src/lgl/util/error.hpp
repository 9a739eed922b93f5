// Error types shared by all layers: bad user input (exit code 2) vs. internal failure.
#pragma once

#include <stdexcept>
#include <string>

namespace lgl {

/// Bad input from a user: a malformed file, formula, config, JSON field or state. The message names
/// what and where (e.g. "scene.json: cars[2].v: expected a number"). The CLI exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace lgl
