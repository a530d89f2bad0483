// Errors a user can act on. Every failure wetdem reports is an Error with a complete sentence:
// which key or file, which value, what is allowed.
#pragma once

#include <stdexcept>
#include <string>

namespace wetdem {

// Bad input: a case key, a particle list, a command-line option.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A run that cannot go on: a numeric blow-up, a failed write, a corrupt checkpoint.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace wetdem
