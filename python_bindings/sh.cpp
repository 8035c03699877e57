// Bindings for cpp/sh/: the real SH basis in the seed's convention and order, and projection of
// sampled spherical functions onto it by quadrature or (regularised) least squares.
#include <Eigen/Core>

#include "common.h"
#include "sh/basis.h"
#include "sh/projection.h"
#include "sphere/direction.h"
#include "util/error.h"

namespace plenillum::python {

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// theta and phi broadcast against each other and flattened to 1-D.
std::pair<DoubleArray, DoubleArray> broadcast_angles(const py::object& theta,
                                                     const py::object& phi) {
  py::object np = py::module_::import("numpy");
  py::tuple b = np.attr("broadcast_arrays")(np.attr("asarray")(theta, "float64"),
                                            np.attr("asarray")(phi, "float64"));
  return {DoubleArray::ensure(np.attr("ravel")(b[0])), DoubleArray::ensure(np.attr("ravel")(b[1]))};
}

py::array_t<double> sh_basis(int lmax, const py::object& theta, const py::object& phi) {
  ShBasis basis(lmax);
  auto [t, p] = broadcast_angles(theta, phi);
  py::ssize_t n = t.size(), k = basis.count();
  py::array_t<double> out({n, k});
  double* o = out.mutable_data();
  const double *tp = t.data(), *pp = p.data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t i = 0; i < n; ++i) basis.eval(direction_from_angles(tp[i], pp[i]), o + i * k);
  }
  return out;
}

py::array_t<double> sh_basis_directions(int lmax, const DoubleArray& dirs) {
  if (dirs.ndim() != 2 || dirs.shape(1) != 3)
    throw Error("sh_basis_directions: expected an (N, 3) array of unit vectors");
  ShBasis basis(lmax);
  py::ssize_t n = dirs.shape(0), k = basis.count();
  py::array_t<double> out({n, k});
  double* o = out.mutable_data();
  const double* d = dirs.data();
  {
    py::gil_scoped_release nogil;
    for (py::ssize_t i = 0; i < n; ++i) basis.eval(d[3 * i], d[3 * i + 1], d[3 * i + 2], o + i * k);
  }
  return out;
}

// Coefficients (K, ...) = P · samples for samples shaped (N, ...).
py::array_t<double> apply_projector(const Projector& proj, const DoubleArray& samples) {
  py::ssize_t n = proj.matrix.cols(), k = proj.matrix.rows();
  if (samples.ndim() < 1 || samples.shape(0) != n)
    throw Error("project: samples must have the grid's " + std::to_string(n) +
                " directions along axis 0, got shape[0] = " +
                (samples.ndim() ? std::to_string(samples.shape(0)) : std::string("(scalar)")));
  std::vector<py::ssize_t> shape(samples.shape(), samples.shape() + samples.ndim());
  py::ssize_t columns = n ? samples.size() / n : 0;
  shape[0] = k;
  py::array_t<double> out(shape);
  Eigen::Map<const RowMajor> s(samples.data(), n, columns);
  Eigen::Map<RowMajor> c(out.mutable_data(), k, columns);
  {
    py::gil_scoped_release nogil;
    c.noalias() = proj.matrix * s;
  }
  return out;
}

FitOptions fit_options(int lmax, const std::string& fit, const std::string& regularizer,
                       double lam) {
  return FitOptions{lmax, parse_fit_method(fit, "fit"), parse_regularizer(regularizer, "regularizer"),
                    lam};
}

}  // namespace

void declare_sh(py::module_& m) {
  m.def("sh_count", [](int lmax) { return sh_count(lmax); }, py::arg("lmax"),
        "Number of SH coefficients up to l_max: (lmax+1)**2.");
  m.def(
      "sh_index",
      [](int l, int m) {
        if (l < 0 || m < -l || m > l)
          throw Error("sh_index: need l >= 0 and -l <= m <= l, got l=" + std::to_string(l) +
                      ", m=" + std::to_string(m));
        return sh_index(l, m);
      },
      py::arg("l"), py::arg("m"), "Index of Y_lm in every coefficient vector: l*l + l + m.");
  m.def("sh_basis", &sh_basis, py::arg("lmax"), py::arg("theta"), py::arg("phi"), R"doc(
Real spherical harmonics Y_lm(theta, phi) up to l_max, shape (N, (lmax+1)**2), float64.

theta and phi are broadcast against each other and flattened to N values. The seed's
convention: orthonormal on the sphere, Condon-Shortley phase, cos(m phi) for m > 0 and
sin(|m| phi) for m < 0, column l*l + l + m; theta from +y, phi from +x towards +z.)doc");
  m.def("sh_basis_directions", &sh_basis_directions, py::arg("lmax"), py::arg("directions"),
        "sh_basis for an (N, 3) array of unit vectors in the core frame.");
  m.def(
      "design_matrix",
      [](const SphereGrid& grid, int lmax) {
        Eigen::MatrixXd y = design_matrix(grid, lmax);
        RowMajor r = y;  // numpy's C order
        std::vector<double> v(r.data(), r.data() + r.size());
        return adopt_vector(std::move(v), {y.rows(), y.cols()});
      },
      py::arg("grid"), py::arg("lmax"), "The (grid.size, K) matrix Y[i, k] = Y_k(direction i).");

  py::class_<Projector>(m, "Projector", R"doc(
The K x N matrix P taking a grid's N samples of a spherical function to its K SH coefficients,
built by quadrature (exact up to grid.max_exact_lmax) or by least squares ("lsq"), optionally
regularised ("tikhonov" or "laplace_beltrami" with weight lam). Raises PlenillumError, naming the
largest l_max the grid supports, when the grid cannot support the requested l_max.)doc")
      .def(py::init([](const SphereGrid& grid, int lmax, const std::string& fit,
                       const std::string& regularizer, double lam) {
             return make_projector(grid, fit_options(lmax, fit, regularizer, lam));
           }),
           py::arg("grid"), py::arg("lmax") = 4, py::arg("fit") = "quadrature",
           py::arg("regularizer") = "none", py::arg("lam") = 0.0)
      .def_property_readonly("lmax", [](const Projector& p) { return p.options.lmax; })
      .def_property_readonly("fit", [](const Projector& p) { return to_string(p.options.method); })
      .def_property_readonly("regularizer",
                             [](const Projector& p) { return to_string(p.options.regularizer); })
      .def_property_readonly("lam", [](const Projector& p) { return p.options.lambda; })
      .def_readonly("condition_number", &Projector::condition_number,
                    "Condition number of the (regularised) system actually solved; 1 for "
                    "quadrature.")
      .def_readonly("design_condition", &Projector::design_condition,
                    "sigma_max/sigma_min of the bare N x K design matrix.")
      .def_property_readonly(
          "matrix",
          [](py::object self) {
            const auto& mat = self.cast<const Projector&>().matrix;
            py::ssize_t k = mat.rows(), n = mat.cols(), d = sizeof(double);
            py::array_t<double> a({k, n}, {d, d * k}, mat.data(), self);
            a.attr("setflags")(py::arg("write") = false);
            return a;
          },
          "P as a read-only (K, N) view (coefficients = P @ samples).")
      .def("summary", &Projector::summary)
      .def("apply", &apply_projector, py::arg("samples"),
           "Coefficients (K, ...) for samples shaped (N, ...).")
      .def("__repr__", [](const Projector& p) { return "<Projector " + p.summary() + ">"; });

  m.def(
      "project",
      [](const DoubleArray& samples, const Projector& projector) {
        return apply_projector(projector, samples);
      },
      py::arg("samples"), py::arg("projector"),
        "Projects samples shaped (grid.size, ...) with a ready Projector: returns (K, ...).");
  m.def(
      "project",
      [](const DoubleArray& samples, const SphereGrid& grid, int lmax, const std::string& fit,
         const std::string& regularizer, double lam) {
        return apply_projector(make_projector(grid, fit_options(lmax, fit, regularizer, lam)),
                               samples);
      },
      py::arg("samples"), py::arg("grid"), py::arg("lmax") = 4, py::arg("fit") = "quadrature",
      py::arg("regularizer") = "none", py::arg("lam") = 0.0, R"doc(
SH coefficients of sampled spherical functions, projected along axis 0.

samples has shape (grid.size, ...): axis 0 runs over the grid's directions in sample order.
Returns float64 coefficients of shape (K, ...), K = (lmax+1)**2, in the order l*l + l + m.)doc");
}

}  // namespace plenillum::python
