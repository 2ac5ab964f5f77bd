// The commands' libraries in Python: each mechsearch command that measures something is a
// function of mechsearch._core taking the object set, its options and a configuration (a
// dict over the defaults, as Episode takes), returning the figures the command writes as
// JSON, as a dict. The GIL is released while they run.
#pragma once

#include <pybind11/pybind11.h>

namespace mechsearch::python {

// heap_stats, grasp_tables, perception_eval, physics_sweep, scaling
void BindCommands(pybind11::module_& m);

}  // namespace mechsearch::python
