#include "statistics.h"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "mechsearch/base/statistics.h"
#include "mechsearch/report/compare.h"

namespace mechsearch::python {
namespace {

namespace py = pybind11;
using py::literals::operator""_a;

py::tuple Pair(const Interval& i) { return py::make_tuple(i.low, i.high); }

py::dict DifferenceDict(const DifferenceEstimate& d) {
  return py::dict("n"_a = d.n, "difference"_a = d.difference, "se"_a = d.se, "ci"_a = Pair(d.ci),
                  "p_value"_a = d.p_value);
}

}  // namespace

void BindStatistics(py::module_& m) {
  // intervals and tests (base/statistics.h): the same figures as the reports'
  m.def(
      "wilson_interval",
      [](long k, long n, double confidence) { return Pair(WilsonInterval(k, n, confidence)); },
      "successes"_a, "trials"_a, "confidence"_a = kConfidence,
      "Wilson's score interval (low, high) for successes of trials");
  m.def(
      "exact_interval",
      [](long k, long n, double confidence) { return Pair(ExactInterval(k, n, confidence)); },
      "successes"_a, "trials"_a, "confidence"_a = kConfidence,
      "The exact (Clopper-Pearson) interval (low, high), the reports' interval for rates");
  m.def(
      "mean_estimate",
      [](const std::vector<double>& v, double confidence) {
        const MeanEstimate e = EstimateMean(v, confidence);
        return py::dict("n"_a = e.n, "mean"_a = e.mean, "sd"_a = e.sd, "se"_a = e.se,
                        "ci"_a = Pair(e.ci));
      },
      "values"_a, "confidence"_a = kConfidence,
      "The mean with its standard error and Student t interval");
  m.def(
      "bootstrap_mean_interval",
      [](const std::vector<double>& v, int resamples, uint64_t seed, double confidence) {
        return Pair(BootstrapMeanInterval(v, resamples, seed, confidence));
      },
      "values"_a, "resamples"_a = 2000, "seed"_a = 0, "confidence"_a = kConfidence,
      "The seeded percentile bootstrap interval of the mean");
  m.def(
      "paired_difference",
      [](const std::vector<double>& a, const std::vector<double>& b, double confidence) {
        return DifferenceDict(PairedDifference(a, b, confidence));
      },
      "a"_a, "b"_a, "confidence"_a = kConfidence,
      "b - a over matched pairs: mean, SE, t interval and the paired t test's p-value");
  m.def(
      "paired_rate_difference",
      [](const std::vector<bool>& a, const std::vector<bool>& b, double confidence) {
        return DifferenceDict(PairedRateDifference(std::vector<char>(a.begin(), a.end()),
                                                   std::vector<char>(b.begin(), b.end()),
                                                   confidence));
      },
      "a"_a, "b"_a, "confidence"_a = kConfidence,
      "b's success rate - a's over the same heaps: Agresti-Min interval, McNemar's exact p");
  m.def("mcnemar_exact_p", &McNemarExactP, "only_a"_a, "only_b"_a,
        "McNemar's exact two-sided p-value from the discordant pairs");
  m.def(
      "independent_difference",
      [](double a, double se_a, double b, double se_b, double confidence) {
        return DifferenceDict(IndependentDifference(a, se_a, b, se_b, confidence));
      },
      "a"_a, "se_a"_a, "b"_a, "se_b"_a, "confidence"_a = kConfidence,
      "b - a of two independent estimates with their SEs: normal interval and z test");
  m.def(
      "within_noise",
      [](double difference, double se, double k) {
        DifferenceEstimate d;
        d.difference = difference, d.se = se;
        return WithinNoise(d, k);
      },
      "difference"_a, "se"_a, "k"_a = 2.0,
      "The project's equivalence criterion: |difference| <= k standard errors of it");
  // the comparison of two runs (`mechsearch study compare`)
  m.def(
      "compare_studies",
      [](const std::vector<std::filesystem::path>& a, const std::vector<std::filesystem::path>& b,
         const std::string& baseline, double confidence) {
        CompareConfig c{a, b, baseline, confidence};
        const std::string json = [&] {
          py::gil_scoped_release release;
          return ComparisonToJson(CompareStudies(c)).dump();
        }();
        return py::module_::import("json").attr("loads")(json);
      },
      "a"_a, "b"_a, "baseline"_a = "", "confidence"_a = kConfidence,
      "Two sides' run folders compared on their shared heaps, as `mechsearch study compare "
      "--json` writes it");
}

}  // namespace mechsearch::python
