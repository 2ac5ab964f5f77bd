// The statistics module and the comparison of two runs, bound into mechsearch._core.
#pragma once

#include <pybind11/pybind11.h>

namespace mechsearch::python {

// wilson_interval, mean_estimate, bootstrap_mean_interval, paired_difference,
// paired_rate_difference, mcnemar_exact_p, independent_difference, within_noise,
// compare_studies
void BindStatistics(pybind11::module_& m);

}  // namespace mechsearch::python
