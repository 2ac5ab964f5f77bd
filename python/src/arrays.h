// NumPy arrays over OpenCV images and Eigen vectors, for the bindings.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace mechsearch::python {

namespace py = pybind11;

// a read-only array over the image's pixels, without a copy: the array keeps the image's
// buffer alive (a cv::Mat header shares it by reference count). Read-only because the
// C++ side may still read the same pixels (a trial's observation).
py::object ImageArray(const cv::Mat& image);

// an image copied from a 2-D (or H x W x C) array of the given element type; throws
// std::invalid_argument naming `what` for another shape or type
cv::Mat ArrayImage(const py::array& array, int cv_depth, int channels, const std::string& what);

// a vector of 3 finite numbers from any sequence; throws std::invalid_argument naming `what`
Eigen::Vector3d Vector3(const py::handle& value, const std::string& what);
py::list List3(const Eigen::Vector3d& v);

// a small dense matrix as a float64 array (copied)
template <typename Matrix>
py::array_t<double> MatrixArray(const Matrix& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto r = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < r.shape(0); ++i)
    for (py::ssize_t j = 0; j < r.shape(1); ++j)
      r(i, j) = m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  return a;
}

}  // namespace mechsearch::python
