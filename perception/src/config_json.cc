// The JSON form of perception's parameter structs: one field list each, for both directions.
#include <nlohmann/json.hpp>

#include "mechsearch/base/json_fields.h"
#include "mechsearch/perception/recognition.h"
#include "mechsearch/perception/segmentation.h"

namespace mechsearch {

using json_fields::InRange;
using json_fields::NonNegative;
using json_fields::OneOf;
using json_fields::Positive;

template <class V>
void Fields(V& v, ForegroundParams& f) {
  v("floor_margin", f.floor_margin);
  v("wall_margin", f.wall_margin);
  v("max_height", f.max_height);
}
MECHSEARCH_JSON_FIELDS(ForegroundParams)

template <class V>
void Fields(V& v, ColourCueParams& c) {
  v("use", c.use);
  v("edge", c.edge, NonNegative{});
  v("merge", c.merge, NonNegative{});
  v("merge_across_jump", c.merge_across_jump, NonNegative{});
  v("min_shared", c.min_shared, NonNegative{});
  v("dark", c.dark, InRange{0, 255});
  v("keep_creases", c.keep_creases);
}
MECHSEARCH_JSON_FIELDS(ColourCueParams)

template <class V>
void Fields(V& v, SegmentationParams& s) {
  v("foreground", s.foreground);
  v("colour", s.colour);
  v("smooth", s.smooth);
  v("jump", s.jump);
  v("jump_rel", s.jump_rel);
  v("slope_ratio", s.slope_ratio);
  v("crease_step", s.crease_step);
  v("crease", s.crease);
  v("min_seed", s.min_seed, NonNegative{});
  v("min_area", s.min_area, NonNegative{});
  v("hole_fill", s.hole_fill);
  v("merge_cavities", s.merge_cavities);
  v("cavity_enclosed", s.cavity_enclosed);
  v("cavity_open", s.cavity_open);
  v("cavity_depth", s.cavity_depth);
}
MECHSEARCH_JSON_FIELDS(SegmentationParams)

template <class V>
void Fields(V& v, RecognitionParams& r) {
  v("threshold", r.threshold, InRange{0, 1});
  v("min_pixels", r.min_pixels, NonNegative{});
  v("colour_scale", r.colour_scale);
  v("size_slack", r.size_slack);
  v("margin_floor", r.margin_floor);
  v("margin", r.margin);
  v("width_bound", r.width_bound);
}
MECHSEARCH_JSON_FIELDS(RecognitionParams)

}  // namespace mechsearch
