// plenillum._core: the C++ core for Python. Each declare_<concern> lives in its own binding file
// next to its docstrings; this file only calls them all.
#include "common.h"

PYBIND11_MODULE(_core, m) {
  using namespace plenillum::python;
  m.doc() = "plenillum core: sphere grid, spherical harmonics, captures, .pif files, relighting.";
  m.attr("__version__") = PLENILLUM_VERSION;
  declare_errors(m);
  declare_sphere(m);
  declare_sh(m);
  declare_image(m);
  declare_capture(m);
  declare_maps(m);
  declare_pif(m);
  declare_encode(m);
  declare_relight(m);
  declare_povray(m);
  declare_lightfield(m);
  declare_export(m);
}
