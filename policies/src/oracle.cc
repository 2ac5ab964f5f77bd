#include "mechsearch/policies/oracle.h"

namespace mechsearch {

Observation OracleObservation(HeapSim& sim, Renderer& renderer, unsigned what) {
  const Camera& cam = sim.scene().spec.camera;
  Frame f = renderer.Render(sim.model(), sim.data(), cam, kRenderDepth | kRenderModal | what);
  const int target = sim.scene().heap.target;
  int target_label = 0;
  if (target >= 0 && !sim.parked(target) && cv::countNonZero(f.modal == target + 1) > 0)
    target_label = target + 1;
  return MakeObservation(f.depth, f.rgb, f.modal, cam, sim.bin(), target_label);
}

}  // namespace mechsearch
