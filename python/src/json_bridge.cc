#include "json_bridge.h"

#include <stdexcept>

namespace mechsearch::python {

py::object ToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

nlohmann::json FromPython(const py::handle& value, const std::string& what) {
  const std::string text = py::str(py::module_::import("json").attr("dumps")(value));
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw std::invalid_argument(what + ": " + e.what());
  }
}

SimulationConfig ConfigOf(const py::handle& overrides) {
  if (overrides.is_none()) return {};
  return ConfigFromJson(FromPython(overrides, "config"));
}

}  // namespace mechsearch::python
