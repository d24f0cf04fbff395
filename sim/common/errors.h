// Error kinds, after Drake: a UserError is bad input (a file, an option, an action) and carries a
// one-line message for the person who gave it; broken invariants are bugs and use assert.
#pragma once

#include <stdexcept>
#include <string>

namespace ortamp {

class UserError : public std::runtime_error {
 public:
  explicit UserError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace ortamp
