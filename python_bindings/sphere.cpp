// Bindings for cpp/sphere/: the light-direction grid with its quadrature, directions ↔ angles in
// the seed's formula, and the renderers' world frames.
#include <pybind11/stl.h>

#include "common.h"
#include "sphere/direction.h"
#include "sphere/grid.h"
#include "sphere/world_frame.h"
#include "util/error.h"

namespace plenillum::python {

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Applies `map` to a (3,) vector or to every row of an (N, 3) array, keeping the shape.
template <typename Map>
py::array_t<double> map_vectors(const DoubleArray& v, const char* what, Map map) {
  bool single = v.ndim() == 1 && v.shape(0) == 3;
  if (!single && !(v.ndim() == 2 && v.shape(1) == 3))
    throw Error(std::string(what) + ": expected a (3,) or (N, 3) array of vectors");
  py::ssize_t n = single ? 1 : v.shape(0);
  std::vector<double> out(size_t(n) * 3);
  const double* in = v.data();
  for (py::ssize_t i = 0; i < n; ++i) {
    Vec3 r = map(Vec3{in[3 * i], in[3 * i + 1], in[3 * i + 2]});
    out[3 * i] = r.x, out[3 * i + 1] = r.y, out[3 * i + 2] = r.z;
  }
  if (single) return adopt_vector(std::move(out), {3});
  return adopt_vector(std::move(out), {n, 3});
}

void declare_grid(py::module_& m) {
  py::class_<SphereGrid>(m, "SphereGrid", R"doc(
The n_theta x n_phi grid of light directions (the seed's Fig. 3) with exact quadrature weights.

Rows are placed by `layout` ("gauss_legendre" (default), "fejer", "clenshaw_curtis",
"driscoll_healy", "upper_hemisphere"); columns are phi_j = 2*pi*j/n_phi. Sample i is
row i // n_phi, column i % n_phi. Raises PlenillumError for sizes the layout cannot build.)doc")
      .def(py::init([](int n_theta, int n_phi, const std::string& layout) {
             return SphereGrid(GridSpec{n_theta, n_phi, parse_grid_layout(layout, "layout")});
           }),
           py::arg("n_theta"), py::arg("n_phi"), py::arg("layout") = "gauss_legendre")
      .def_property_readonly("size", &SphereGrid::size, "Number of directions, n_theta*n_phi.")
      .def_property_readonly("n_theta", &SphereGrid::n_theta)
      .def_property_readonly("n_phi", &SphereGrid::n_phi)
      .def_property_readonly(
          "layout", [](const SphereGrid& g) { return to_string(g.spec().layout); })
      .def_property_readonly(
          "thetas",
          [](py::object self) {
            const auto& t = self.cast<const SphereGrid&>().thetas();
            return view_array(const_cast<double*>(t.data()), {py::ssize_t(t.size())}, self,
                              false);
          },
          "Row polar angles theta_i (n_theta,), from +y; a read-only view.")
      .def_property_readonly(
          "phis",
          [](const SphereGrid& g) {
            std::vector<double> p(g.n_phi());
            for (int j = 0; j < g.n_phi(); ++j) p[j] = g.phi(j);
            return adopt_vector(std::move(p), {g.n_phi()});
          },
          "Column azimuths phi_j (n_phi,), from +x towards +z.")
      .def_property_readonly(
          "directions",
          [](const SphereGrid& g) {
            std::vector<double> d(size_t(g.size()) * 3);
            for (int i = 0; i < g.size(); ++i) {
              Vec3 v = g.direction(i);
              d[3 * i] = v.x, d[3 * i + 1] = v.y, d[3 * i + 2] = v.z;
            }
            return adopt_vector(std::move(d), {g.size(), 3});
          },
          "Unit directions (size, 3) in the core frame (y up), in sample order.")
      .def_property_readonly(
          "weights",
          [](const SphereGrid& g) {
            std::vector<double> w(g.size());
            for (int i = 0; i < g.size(); ++i) w[i] = g.weight(i);
            return adopt_vector(std::move(w), {g.size()});
          },
          "Quadrature weights (size,): sum(w*f(dirs)) ~ integral of f over the sphere (4*pi in "
          "total on full-sphere grids).")
      .def_property_readonly("max_exact_lmax", &SphereGrid::max_exact_lmax,
                             "Largest l_max projected exactly by quadrature (-1: none).")
      .def_property_readonly("max_lsq_lmax", &SphereGrid::max_lsq_lmax,
                             "Largest l_max a least-squares fit can be full rank on.")
      .def_property_readonly("exact_row_degree", &SphereGrid::exact_row_degree,
                             "Largest degree in cos(theta) the row rule integrates exactly.")
      .def_property_readonly("covers_sphere", &SphereGrid::covers_sphere)
      .def("index", &SphereGrid::index, py::arg("row"), py::arg("col"),
           "Sample index of (row, col): row*n_phi + col.")
      .def("__repr__", [](const SphereGrid& g) {
        return "SphereGrid(" + std::to_string(g.n_theta()) + ", " + std::to_string(g.n_phi()) +
               ", layout='" + to_string(g.spec().layout) + "')";
      });
}

void declare_frames(py::module_& m) {
  py::class_<WorldFrame>(m, "WorldFrame", R"doc(
How a renderer's world coordinates map to the core frame (y up, theta from +y, phi from +x
towards +z). POV-Ray coordinates are the core's as they are; Blender: core = (x, z, -y).)doc")
      .def_readonly("name", &WorldFrame::name)
      .def_property_readonly(
          "matrix",
          [](const WorldFrame& f) {
            std::vector<double> r;
            for (const Vec3& row : f.to_core_matrix.rows) r.insert(r.end(), {row.x, row.y, row.z});
            return adopt_vector(std::move(r), {3, 3});
          },
          "The 3x3 matrix M with core = M @ renderer.")
      .def(
          "to_core",
          [](const WorldFrame& f, const DoubleArray& v) {
            return map_vectors(v, "to_core", [&](Vec3 x) { return f.to_core(x); });
          },
          py::arg("v"), "Renderer coordinates -> core frame, for a (3,) or (N, 3) array.")
      .def(
          "from_core",
          [](const WorldFrame& f, const DoubleArray& v) {
            return map_vectors(v, "from_core", [&](Vec3 x) { return f.from_core(x); });
          },
          py::arg("v"), "Core frame -> renderer coordinates, for a (3,) or (N, 3) array.")
      .def("__repr__", [](const WorldFrame& f) { return "world_frame('" + f.name + "')"; });

  m.def(
      "world_frame", [](const std::string& name) { return world_frame_by_name(name, "frame"); },
      py::arg("name"), "The world frame named 'povray', 'blender' or 'core'.");

  m.def(
      "direction_from_angles",
      [](const DoubleArray& theta, const DoubleArray& phi) {
        auto b = py::module_::import("numpy").attr("broadcast_arrays")(theta, phi);
        DoubleArray t = DoubleArray::ensure(b.attr("__getitem__")(0).attr("ravel")());
        DoubleArray p = DoubleArray::ensure(b.attr("__getitem__")(1).attr("ravel")());
        std::vector<double> d(size_t(t.size()) * 3);
        for (py::ssize_t i = 0; i < t.size(); ++i) {
          Vec3 v = plenillum::direction_from_angles(t.data()[i], p.data()[i]);
          d[3 * i] = v.x, d[3 * i + 1] = v.y, d[3 * i + 2] = v.z;
        }
        return adopt_vector(std::move(d), {t.size(), 3});
      },
      py::arg("theta"), py::arg("phi"),
      "Unit vectors (N, 3) V = (sin t cos p, cos t, sin t sin p) for broadcast theta, phi.");
  m.def(
      "angles_from_direction",
      [](const DoubleArray& v) {
        bool single = v.ndim() == 1 && v.shape(0) == 3;
        if (!single && !(v.ndim() == 2 && v.shape(1) == 3))
          throw Error("angles_from_direction: expected a (3,) or (N, 3) array of vectors");
        py::ssize_t n = single ? 1 : v.shape(0);
        std::vector<double> out(size_t(n) * 2);
        for (py::ssize_t i = 0; i < n; ++i) {
          const double* x = v.data() + 3 * i;
          SphericalAngles a = plenillum::angles_from_direction(Vec3{x[0], x[1], x[2]});
          out[2 * i] = a.theta, out[2 * i + 1] = a.phi;
        }
        if (single) return adopt_vector(std::move(out), {2});
        return adopt_vector(std::move(out), {n, 2});
      },
      py::arg("v"),
      "(theta, phi) as a (2,) or (N, 2) array for a (3,) or (N, 3) array of vectors (need not be "
      "normalised): the inverse of direction_from_angles.");
}

}  // namespace

void declare_sphere(py::module_& m) {
  declare_grid(m);
  declare_frames(m);
}

}  // namespace plenillum::python
