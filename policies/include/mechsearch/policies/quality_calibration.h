// A planner's quality as the probability that its grasp holds (GQ-CNN's output, which the
// seed's action selector compares across its two grippers): a monotone map fitted to the
// outcomes of executed grasps.
#pragma once

#include <vector>

#include "mechsearch/base/json_fields.h"

namespace mechsearch {

// piecewise linear through its knots and constant beyond them; no knots: the identity. A
// map holds only for the planner, execution and heaps it was fitted on. Copyable value
// type; the knots are checked when read from JSON and when a planner is made.
struct QualityCalibration {
  std::vector<double> quality;  // the planner's own quality at each knot, increasing
  std::vector<double> success;  // the fraction of grasps that held there, non-decreasing

  bool identity() const { return quality.empty(); }
  // throws ConfigError unless the lists have equal lengths, quality strictly increases and
  // success never decreases within [0, 1]
  void Validate() const;
  // the calibrated quality; NaN passes through
  double operator()(double q) const;
};
MECHSEARCH_DECLARE_JSON(QualityCalibration);

// the image planners' calibrations the physical mode runs with by default: fitted by
// `eval grasps --fit-calibration` to 4,155 suction and 471 jaw grasps planned on 200 heaps
// each of 10, 15 and 20 objects within the YuMi's payload (heap.max_object_mass 0.5; base
// seed 2026, none of the study's heaps) at the default planner and execution, 30 grasps or
// more behind each knot. On the set's uncapped masses a suction holds less often than they
// say. docs/physical_mode.md ("The quality as a probability") has the command.
QualityCalibration PhysicalSuctionCalibration();
QualityCalibration PhysicalJawCalibration();

// one executed (or planned and not executable) grasp: its quality and whether it held
struct GraspOutcome {
  double quality = 0.0;
  bool success = false;
};

// the isotonic (pool-adjacent-violators) fit of success on quality, blocks of equal rate
// pooled too, then merged with a neighbour (the one of closer rate) until each holds at
// least min_block grasps; a knot per block at its mean quality and success rate. Equal
// qualities share a block. Throws std::invalid_argument on no
// outcomes, a non-finite quality or min_block < 1.
QualityCalibration FitQualityCalibration(std::vector<GraspOutcome> outcomes, int min_block);

}  // namespace mechsearch
