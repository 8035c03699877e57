// Exceptions: plenillum::Error becomes plenillum.PlenillumError (a ValueError: the input was
// bad, and the message names the file and field); Cancelled becomes plenillum.Cancelled, a
// KeyboardInterrupt, since it is the user stopping the work from a progress callback.
#include "common.h"
#include "util/error.h"

namespace plenillum::python {

void declare_errors(py::module_& m) {
  auto& error = py::register_exception<Error>(m, "PlenillumError", PyExc_ValueError);
  error.attr("__doc__") =
      "Bad input to plenillum: the message names the file and the field or pixel at fault.";
  auto& cancelled = py::register_exception<Cancelled>(m, "Cancelled", PyExc_KeyboardInterrupt);
  cancelled.attr("__doc__") = "Long work stopped because a progress callback returned False.";
}

}  // namespace plenillum::python
