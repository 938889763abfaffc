// Exceptions thrown by the library. Messages always name the variable, file or line at fault.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <strata/core/key.hpp>

namespace strata {

/// A key is missing from Values, or holds another type than the one asked for.
class ValuesError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The linear system is singular: the variables listed are not constrained by the factors.
class UnderconstrainedError : public std::runtime_error {
 public:
  UnderconstrainedError(const std::string& what, std::vector<Key> keys)
      : std::runtime_error(what), keys_(std::move(keys)) {}
  const std::vector<Key>& keys() const { return keys_; }

 private:
  std::vector<Key> keys_;
};

/// Bad input data (a dataset line, a file): the message names file and line.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace strata
