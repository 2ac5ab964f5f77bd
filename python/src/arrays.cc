// NumPy arrays over OpenCV images, and the checks on arrays coming from Python.
#include "arrays.h"

namespace mechsearch::python {

py::object ImageArray(const cv::Mat& image) {
  if (image.empty()) return py::none();
  if (!image.isContinuous()) return ImageArray(image.clone());
  py::dtype dtype;
  switch (image.depth()) {
    case CV_8U:
      dtype = py::dtype::of<uint8_t>();
      break;
    case CV_16U:
      dtype = py::dtype::of<uint16_t>();
      break;
    case CV_32S:
      dtype = py::dtype::of<int32_t>();
      break;
    case CV_32F:
      dtype = py::dtype::of<float>();
      break;
    default:
      throw std::invalid_argument("an image of an unsupported element type");
  }
  // the capsule owns a header sharing the pixels
  auto* keep = new cv::Mat(image);
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  std::vector<py::ssize_t> shape = {image.rows, image.cols};
  std::vector<py::ssize_t> strides = {static_cast<py::ssize_t>(image.step[0]),
                                      static_cast<py::ssize_t>(image.elemSize())};
  if (image.channels() > 1) {
    shape.push_back(image.channels());
    strides.push_back(static_cast<py::ssize_t>(image.elemSize1()));
  }
  py::array a(dtype, shape, strides, keep->data, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

cv::Mat ArrayImage(const py::array& array, int cv_depth, int channels, const std::string& what) {
  const py::dtype want = cv_depth == CV_32F   ? py::dtype::of<float>()
                         : cv_depth == CV_16U ? py::dtype::of<uint16_t>()
                                              : py::dtype::of<uint8_t>();
  if (!array.dtype().is(want) && array.dtype().kind() != want.kind()) {
    throw std::invalid_argument(what + ": expected dtype " +
                                py::str(py::object(want)).cast<std::string>() + ", got " +
                                py::str(py::object(array.dtype())).cast<std::string>());
  }
  const int dims = channels > 1 ? 3 : 2;
  if (array.ndim() != dims || (dims == 3 && array.shape(2) != channels)) {
    throw std::invalid_argument(
        what + ": expected a " +
        (dims == 2 ? std::string("2-D (H, W)") : "(H, W, " + std::to_string(channels) + ")") +
        " array");
  }
  if (array.shape(0) < 1 || array.shape(1) < 1 || array.shape(0) > 8192 || array.shape(1) > 8192) {
    throw std::invalid_argument(what + ": image size outside 1..8192 pixels");
  }
  // a contiguous copy of the wanted type
  const py::object typed = array.dtype().is(want) ? py::object(array) : array.attr("astype")(want);
  py::array c = py::array::ensure(typed, py::array::c_style);
  if (!c) throw std::invalid_argument(what + ": not convertible to a contiguous array");
  const cv::Mat view(static_cast<int>(c.shape(0)), static_cast<int>(c.shape(1)),
                     CV_MAKETYPE(cv_depth, channels), const_cast<void*>(c.data()));
  return view.clone();
}

Eigen::Vector3d Vector3(const py::handle& value, const std::string& what) {
  Eigen::Vector3d v;
  try {
    const std::vector<double> x = value.cast<std::vector<double>>();
    if (x.size() != 3) throw std::invalid_argument("");
    v = Eigen::Vector3d(x[0], x[1], x[2]);
  } catch (const std::exception&) {
    throw std::invalid_argument(what + ": expected 3 numbers");
  }
  if (!v.allFinite()) throw std::invalid_argument(what + ": not finite");
  return v;
}

py::list List3(const Eigen::Vector3d& v) {
  py::list l;
  for (int i = 0; i < 3; ++i) l.append(v[i]);
  return l;
}

}  // namespace mechsearch::python
