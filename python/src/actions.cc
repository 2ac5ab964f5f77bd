#include "actions.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <pybind11/stl.h>

#include "arrays.h"

namespace mechsearch::python {

Primitive PrimitiveOf(const py::handle& value) {
  if (py::isinstance<py::int_>(value)) {
    const int k = value.cast<int>();
    if (k < 0 || k > 2)
      throw std::invalid_argument("primitive " + std::to_string(k) + " is not 0-2");
    return static_cast<Primitive>(k);
  }
  if (!py::isinstance<py::str>(value))
    throw std::invalid_argument("primitive: expected a name (suction, jaw, push) or 0-2");
  return ParsePrimitive(value.cast<std::string>());
}

py::dict ActionDict(const Action& a, int label) {
  py::dict d;
  d["primitive"] = PrimitiveName(a.primitive);
  d["label"] = label;
  d["valid"] = a.valid;
  d["quality"] = a.quality;
  d["reason"] = a.reason;
  d["position"] = List3(a.position);
  d["direction"] = List3(a.direction);
  if (a.primitive == Primitive::kParallelJaw) {
    d["approach"] = List3(a.approach);
    d["width"] = a.width;
  }
  if (a.primitive == Primitive::kPush) d["end"] = List3(a.end);
  d["pixel"] = py::make_tuple(a.pixel_u, a.pixel_v);
  return d;
}

Action ActionFromParameters(Primitive p, const py::dict& d, double push_length) {
  Action a;
  a.primitive = p;
  a.valid = true;
  auto get = [&](const char* key) -> py::object {
    return d.contains(key) ? py::object(d[key]) : py::object(py::none());
  };
  if (get("position").is_none())
    throw std::invalid_argument(std::string(PrimitiveName(p)) + " action: 'position' is required");
  a.position = Vector3(get("position"), "position");
  if (!get("quality").is_none()) {
    a.quality = get("quality").cast<double>();
    if (!std::isfinite(a.quality)) throw std::invalid_argument("quality: not finite");
  }
  if (p == Primitive::kPush) {
    // a push: start and end, or start, direction and (default) length
    if (!get("end").is_none()) {
      a.end = Vector3(get("end"), "end");
      a.direction = a.end - a.position;
    } else if (!get("direction").is_none()) {
      a.direction = Vector3(get("direction"), "direction");
      const double length = get("length").is_none() ? push_length : get("length").cast<double>();
      if (!(length > 0) || !std::isfinite(length))
        throw std::invalid_argument("length: must be positive");
      if (a.direction.norm() < 1e-9) throw std::invalid_argument("direction: zero length");
      a.end = a.position + length * a.direction.normalized();
    } else {
      throw std::invalid_argument("push action: 'end' or 'direction' is required");
    }
  } else {
    if (get("direction").is_none())
      throw std::invalid_argument(std::string(PrimitiveName(p)) +
                                  " action: 'direction' is required");
    a.direction = Vector3(get("direction"), "direction");
    if (!get("approach").is_none()) a.approach = Vector3(get("approach"), "approach");
    if (!get("width").is_none()) a.width = get("width").cast<double>();
  }
  if (a.direction.norm() < 1e-9) throw std::invalid_argument("direction: zero length");
  if (a.approach.norm() < 1e-9) throw std::invalid_argument("approach: zero length");
  // unit vectors as given (a planner's own are kept bit for bit), others made unit
  for (Eigen::Vector3d* v : {&a.direction, &a.approach}) {
    if (std::abs(v->norm() - 1.0) > 1e-9) v->normalize();
  }
  if (!get("pixel").is_none()) {
    const auto uv = get("pixel").cast<std::pair<int, int>>();
    a.pixel_u = uv.first, a.pixel_v = uv.second;
  }
  return a;
}

Decision DecisionOf(Episode& e, const py::dict& action) {
  try {
    if (!action.contains("primitive"))
      throw std::invalid_argument("action: 'primitive' is required");
    const py::object prim = action["primitive"];
    Decision d;
    if (py::isinstance<py::str>(prim) && prim.cast<std::string>() == "stop") {
      // the policy stops: no action (or the push limit it says it hit)
      d.stop = action.contains("push_limit") && action["push_limit"].cast<bool>()
                   ? StopReason::kPushLimit
                   : StopReason::kNoAction;
      d.reason =
          action.contains("reason") ? action["reason"].cast<std::string>() : "the policy stopped";
      return d;
    }
    const Primitive p = PrimitiveOf(prim);
    if (!action.contains("label")) throw std::invalid_argument("action: 'label' is required");
    d.label = action["label"].cast<int>();
    d.act = true;
    // a plan that says it is none is not executed
    if (action.contains("valid") && !action["valid"].cast<bool>()) {
      const std::string why =
          action.contains("reason") ? action["reason"].cast<std::string>() : std::string();
      throw std::invalid_argument("the " + std::string(PrimitiveName(p)) + " action on label " +
                                  std::to_string(d.label) + " is not valid: " + why);
    }
    if (action.contains("position")) {
      d.action = ActionFromParameters(p, action, e.config().trial.planner.push_length);
    } else {
      // the planner chooses, as plan() would
      py::gil_scoped_release release;
      d.action = e.Plan(p, d.label);
    }
    if (!d.action.valid)
      throw std::invalid_argument("no " + std::string(PrimitiveName(p)) + " action on label " +
                                  std::to_string(d.label) + ": " + d.action.reason);
    return d;
  } catch (const py::cast_error& err) {
    throw std::invalid_argument(std::string("action: a value of the wrong type (") + err.what() +
                                ")");
  }
}

}  // namespace mechsearch::python
