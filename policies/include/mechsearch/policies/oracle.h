// Oracle perception, as in the seed's simulation: masks and the target's identity come
// from the renderer's ground truth; the planners still plan on the rendered depth.
#pragma once

#include "mechsearch/policies/observation.h"
#include "mechsearch/sim/heap_sim.h"
#include "mechsearch/sim/renderer.h"

namespace mechsearch {

// renders the heap from its camera; labels are object index + 1, the target label is the
// heap's target when it shows at least one pixel. what: kRenderRgb to include colour.
Observation OracleObservation(HeapSim& sim, Renderer& renderer, unsigned what = 0);

}  // namespace mechsearch
