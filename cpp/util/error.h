// Error: the one exception type the core throws for bad input. Its message always names the
// file, the field or the pixel at fault, so the CLI and Python can show it as it is.
#pragma once

#include <stdexcept>
#include <string>

namespace plenillum {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Cancellation raised from a progress callback; not an error in the input.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace plenillum
