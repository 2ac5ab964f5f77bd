// Whether a grasp's tool can come in along a straight line to where the grasp is, through
// the simulated scene as it is now: the seed's simulator rejects a grasp whose gripper would
// collide with the bin or other objects on its approach (../shared/seed-rollouts.md). The
// tools are thin rays here, no contact is simulated: rays along the approach through the
// tool's outline (the cup's axis and lip, each finger's cross-section, the palm between
// them) against every geom of the world, MuJoCo's mj_ray.
#pragma once

#include <string>

#include "mechsearch/sim/action.h"
#include "mechsearch/sim/heap_sim.h"

namespace mechsearch {

// the tool's path from approach_distance back along the approach to the grasp. Named
// choices (no source gives them), documented in docs/study/README.md
struct ApproachCheckConfig {
  double approach_distance = 0.5;  // m: from well above any heap in the bin
  // suction: where the cup's axis may first meet the goal around the grasp point, m. The
  // point lies on the mesh; the collision hulls the physics sees lie up to about a centimetre
  // outside it on concave objects
  double axis_early = 0.01, axis_late = 0.005;
  // suction: the lip may meet the goal this much before the axis does, m (a face tilted 30
  // degrees from the axis puts the lip 4.3 mm ahead)
  double lip_standoff = 0.006;
  double finger_reach = 0.005;  // m: the fingertips go this far past the grasp centre
  // m: the clearance the path must have around the modelled tools: the cup's lip ring at
  // cup_radius + margin, each finger margin thicker (outwards, its inner face stays) and
  // margin wider on both sides. 0 is the tools as modelled; a negative margin thins them
  // (the ring down to the axis, a finger to 1 mm), a positive one stands for what is behind
  // them (the cup's holder, the wrist). No source gives the seed's (issue 38 measures it)
  double margin = 0.0;
};

// an empty string when the path of `action` (suction or jaw) to object `goal` is clear, else
// what it meets first, e.g. "the cup's lip meets object 4", "a finger meets the bin".
// Suction (along action.direction): the cup's axis must first meet the goal at
// action.position, and its lip (8 points at tools.cup_radius) meet nothing else before the
// axis does, nor the goal more than lip_standoff before. Jaw: the open fingers
// (tools.jaw_opening apart, finger_thickness x finger_width) move along action.approach
// until their tips are finger_reach past action.position, and the palm between them until it
// is finger_length behind the tips; nothing may lie on their way, the goal included (it must
// fit between the open fingers). config.margin grows (or thins) both outlines. Pushes are
// not checked here.
std::string ApproachCollision(const HeapSim& sim, const Action& action, int goal,
                              const ApproachCheckConfig& config = {});

}  // namespace mechsearch
