"""The statistics every mechsearch report uses, from its C++ module (base/statistics.h), so a
script's figures equal the command's:

- ``exact_interval(successes, trials)``: a rate's exact (Clopper-Pearson) interval, the
  reports'; ``wilson_interval``: Wilson's;
- ``mean_estimate(values)``: a mean with its SE and t interval;
- ``bootstrap_mean_interval(values, resamples, seed)``: the seeded percentile bootstrap;
- ``paired_difference(a, b)``: the paired t test over matched heaps;
- ``paired_rate_difference(a, b)``: paired success, Agresti-Min interval, McNemar's p;
- ``mcnemar_exact_p(only_a, only_b)``, ``independent_difference(a, se_a, b, se_b)``;
- ``within_noise(difference, se)``: the project's criterion, within 2 SE of the difference.
"""

from ._core import (exact_interval, wilson_interval, mean_estimate, bootstrap_mean_interval, paired_difference,
                    paired_rate_difference, mcnemar_exact_p, independent_difference, within_noise)

__all__ = ["exact_interval", "wilson_interval", "mean_estimate", "bootstrap_mean_interval", "paired_difference",
           "paired_rate_difference", "mcnemar_exact_p", "independent_difference", "within_noise"]
