#include "mechsearch/sim/action.h"

#include <stdexcept>

namespace mechsearch {

const char* PrimitiveName(Primitive p) {
  switch (p) {
    case Primitive::kSuction:
      return "suction";
    case Primitive::kParallelJaw:
      return "jaw";
    case Primitive::kPush:
      return "push";
  }
  return "?";
}

Primitive ParsePrimitive(const std::string& name) {
  if (name == "suction") return Primitive::kSuction;
  if (name == "jaw" || name == "parallel-jaw") return Primitive::kParallelJaw;
  if (name == "push") return Primitive::kPush;
  throw std::invalid_argument("unknown primitive '" + name + "' (suction, jaw, push)");
}

const char* RemovalName(Removal r) {
  switch (r) {
    case Removal::kGrasped:
      return "grasped";
    case Removal::kDragged:
      return "dragged";
    case Removal::kPushedOut:
      return "pushed_out";
    case Removal::kFell:
      return "fell";
  }
  return "?";
}

}  // namespace mechsearch
