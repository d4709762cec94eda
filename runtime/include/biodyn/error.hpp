// User-facing errors of the runtime: one line a person can act on (which
// model, coordinate, value, and what was expected).
#pragma once

#include <stdexcept>
#include <string>

namespace biodyn {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace biodyn
