// Actions across the Python boundary: primitives by name or number, actions as dicts and
// back, and a step's dict as the trial's decision.
#pragma once

#include <pybind11/pybind11.h>

#include "episode.h"
#include "mechsearch/sim/action.h"

namespace mechsearch::python {

namespace py = pybind11;

// a primitive from its name (suction, jaw, push) or number 0-2; throws std::invalid_argument
Primitive PrimitiveOf(const py::handle& value);

// an action as Python sees it: the planner's fields, vectors as lists
py::dict ActionDict(const Action& a, int label);

// an action given by its parameters; missing optional fields take the executor's defaults.
// Throws std::invalid_argument naming the field at fault
Action ActionFromParameters(Primitive p, const py::dict& d, double push_length);

// a step's action dict as a decision (a "stop", a planned or a given action); a value of
// the wrong type is std::invalid_argument too
Decision DecisionOf(Episode& e, const py::dict& action);

}  // namespace mechsearch::python
