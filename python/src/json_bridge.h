// JSON and configurations across the Python boundary, through Python's json module.
#pragma once

#include <string>

#include <pybind11/pybind11.h>
#include <nlohmann/json.hpp>

#include "mechsearch/policies/config.h"

namespace mechsearch::python {

namespace py = pybind11;

// a JSON value as the Python object json.loads makes of it
py::object ToPython(const nlohmann::json& j);
// a Python value (dicts, lists, numbers, strings, None) as JSON; throws
// std::invalid_argument naming `what` when it is not JSON
nlohmann::json FromPython(const py::handle& value, const std::string& what);
// the whole configuration from a partial one (a dict or None) over the defaults
SimulationConfig ConfigOf(const py::handle& overrides);

}  // namespace mechsearch::python
