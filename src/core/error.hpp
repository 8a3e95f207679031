#pragma once
#include <stdexcept>
#include <string>

namespace sh {

// Every expected failure (bad input, bad option, missing device) is reported as an Error
// whose message names what was wrong; the CLI prints it and exits non-zero.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// `x` once x.validate() has passed (it throws an Error otherwise): for member initialisers
// that must check an argument before the members built from it.
template <typename T>
const T& validated(const T& x) {
  x.validate();
  return x;
}

}  // namespace sh
