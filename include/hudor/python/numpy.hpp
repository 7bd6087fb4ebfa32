#pragma once
// numpy in, numpy out: the checks every binding makes where a Python value enters (shape, dtype,
// finiteness), with messages that name the function, the argument and what it got, and the
// conversion of hudor's exceptions into Python ones (hudor.Error and one subclass per module).
//
// Arrays are taken as C-contiguous float64 (or float32 / uint8 / bool where the C++ side has that
// type): an argument that already is one is used in place (no copy), anything else numpy can
// convert is converted once. Results are numpy arrays the C++ code writes into directly.

#include <cmath>
#include <cstddef>
#include <initializer_list>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "hudor/core/error.hpp"

namespace hudor {
// Hidden, as pybind11's own namespace is: its types hold Python objects.
namespace python __attribute__((visibility("hidden"))) {

namespace py = pybind11;

/// A C-contiguous array of T: a view of the caller's array when it already is one.
template <class T>
using CArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

/// "(3, 22)": a shape as numpy prints it.
inline std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    if (d > 0) s += ", ";
    s += std::to_string(a.shape(d));
  }
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

/// "(M, 4, 3)" from a list of dimensions, -1 written as the name given for it.
inline std::string expected_string(std::initializer_list<py::ssize_t> dims, const char* free_name = "M") {
  std::string s = "(";
  bool first = true;
  for (const py::ssize_t d : dims) {
    if (!first) s += ", ";
    first = false;
    s += d < 0 ? std::string(free_name) : std::to_string(d);
  }
  if (dims.size() == 1) s += ",";
  return s + ")";
}

/// obj as a C-contiguous array of T; ValueError naming `what` when numpy cannot convert it.
template <class T>
CArray<T> to_array(const py::handle& obj, const std::string& what) {
  if (obj.is_none()) throw py::value_error(what + ": got None, expected an array");
  CArray<T> a = CArray<T>::ensure(obj);
  if (!a) {
    const std::string type = py::str(py::type::handle_of(obj).attr("__name__"));
    throw py::value_error(what + ": a " + type + " cannot be read as an array of " +
                          std::string(py::str(py::dtype::of<T>())));
  }
  return a;
}

/// Whether a's shape is dims (-1: any size, at least 1).
inline bool has_shape(const py::array& a, std::initializer_list<py::ssize_t> dims) {
  if (a.ndim() != static_cast<py::ssize_t>(dims.size())) return false;
  py::ssize_t i = 0;
  for (const py::ssize_t d : dims) {
    if (d >= 0 ? a.shape(i) != d : a.shape(i) < 1) return false;
    ++i;
  }
  return true;
}

/// obj as a C-contiguous array of T of shape dims (-1: any size >= 1); ValueError naming `what`,
/// the shape it has and the one expected.
template <class T>
CArray<T> to_array(const py::handle& obj, const std::string& what, std::initializer_list<py::ssize_t> dims,
                   const char* free_name = "N") {
  CArray<T> a = to_array<T>(obj, what);
  if (!has_shape(a, dims))
    throw py::value_error(what + ": shape " + shape_string(a) + ", expected " + expected_string(dims, free_name));
  return a;
}

/// ValueError naming `what` and the first entry that is NaN or infinite.
template <class T>
void require_finite(const T* data, py::ssize_t count, const std::string& what) {
  for (py::ssize_t i = 0; i < count; ++i)
    if (!std::isfinite(data[i]))
      throw py::value_error(what + ": entry " + std::to_string(i) + " (flat index) is " + std::to_string(data[i]) +
                            ", expected a finite number");
}

/// As above, naming the entry by its index in a ("entry (1, 0, 2)").
template <class T>
void require_finite(const CArray<T>& a, const std::string& what) {
  const T* data = a.data();
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (std::isfinite(data[i])) continue;
    std::string index;
    py::ssize_t rest = i;
    for (py::ssize_t d = a.ndim() - 1; d >= 0; --d) {
      index = std::to_string(rest % a.shape(d)) + (index.empty() ? "" : ", ") + index;
      rest /= a.shape(d);
    }
    if (a.ndim() == 1) index += ",";
    throw py::value_error(what + ": entry (" + index + ") is " + std::to_string(data[i]) + ", expected a finite number");
  }
}

/// The output array: `out` when given (checked: C-contiguous, writeable, of T and of `shape`),
/// else a new one. Lets a loop reuse one result array and allocate nothing per call.
template <class T>
py::array_t<T> output_array(const py::object& out, const std::vector<py::ssize_t>& shape, const std::string& what) {
  if (out.is_none()) return py::array_t<T>(shape);
  if (!py::isinstance<py::array>(out)) throw py::value_error(what + ": out must be a numpy array");
  const auto a = py::reinterpret_borrow<py::array>(out);
  std::string expected = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) expected += (i ? ", " : "") + std::to_string(shape[i]);
  expected += shape.size() == 1 ? ",)" : ")";
  bool same = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; same && i < shape.size(); ++i) same = a.shape(static_cast<py::ssize_t>(i)) == shape[i];
  if (!same) throw py::value_error(what + ": out has shape " + shape_string(a) + ", expected " + expected);
  if (!a.dtype().is(py::dtype::of<T>()))
    throw py::value_error(what + ": out has dtype " + std::string(py::str(a.dtype())) + ", expected " +
                          std::string(py::str(py::dtype::of<T>())));
  if (!(a.flags() & py::array::c_style) || !a.writeable())
    throw py::value_error(what + ": out must be C-contiguous and writeable");
  return py::reinterpret_borrow<py::array_t<T>>(out);
}

/// A copy of a fixed-size or dynamic Eigen vector as a 1-D array.
template <class Derived>
py::array_t<typename Derived::Scalar> vector_to_numpy(const Eigen::DenseBase<Derived>& v) {
  py::array_t<typename Derived::Scalar> out(static_cast<py::ssize_t>(v.size()));
  auto* o = out.mutable_data();
  for (Eigen::Index i = 0; i < v.size(); ++i) o[i] = v.derived().coeff(i);
  return out;
}

/// A copy of an Eigen matrix as a 2-D array of the same rows and columns.
template <class Derived>
py::array_t<typename Derived::Scalar> matrix_to_numpy(const Eigen::DenseBase<Derived>& m) {
  py::array_t<typename Derived::Scalar> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto* o = out.mutable_data();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) o[r * m.cols() + c] = m.derived().coeff(r, c);
  return out;
}

/// A 4 x 4 homogeneous matrix of an isometry.
inline py::array_t<double> pose_to_numpy(const Eigen::Isometry3d& H) { return matrix_to_numpy(H.matrix()); }

/// A row-major 4 x 4 homogeneous matrix as an isometry: finite, last row 0 0 0 1, an orthonormal
/// rotation with determinant 1 (to 1e-6); ValueError naming `what` otherwise.
inline Eigen::Isometry3d pose_from_row_major(const double* data, const std::string& what) {
  require_finite(data, 16, what);
  const Eigen::Matrix4d m = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(data);
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    throw py::value_error(what + ": the last row must be 0 0 0 1");
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double orthonormality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orthonormality > 1e-6 || R.determinant() < 0)
    throw py::value_error(what + ": the top-left 3 x 3 block is not a rotation (|R^T R - I| = " +
                          std::to_string(orthonormality) + ", det " + std::to_string(R.determinant()) + ")");
  Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
  H.linear() = R;
  H.translation() = m.topRightCorner<3, 1>();
  return H;
}

/// A (4, 4) array as an isometry (pose_from_row_major's checks).
inline Eigen::Isometry3d pose_from_numpy(const py::handle& obj, const std::string& what) {
  return pose_from_row_major(to_array<double>(obj, what, {4, 4}).data(), what);
}

/// Registers C++ exception type E as the Python exception `name` in module m, derived from base.
template <class E>
py::object register_error(py::module_& m, const char* name, const py::handle& base) {
  return py::register_exception<E>(m, name, base);
}

/// The Python exception hudor.Error (a ValueError: hudor throws at the boundary where bad input
/// enters) that every hudor exception becomes, keeping the C++ message.
inline py::object register_base_error(py::module_& m) {
  return register_error<hudor::Error>(m, "Error", PyExc_ValueError);
}

}  // namespace python
}  // namespace hudor
