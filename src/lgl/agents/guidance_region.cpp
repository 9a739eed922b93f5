#include "lgl/agents/guidance_region.hpp"

#include <algorithm>

namespace lgl::agents {

namespace {
planning::SltvBoxParams box_params(const guidance::GuidanceArea& area, const planning::RoadGeometry& road,
                                   const GuidanceRegionParams& p) {
  planning::SltvBoxParams box;
  // The area's l is the road's y (lane k centre at k * lane_width); the planner's l is y + w/2.
  const double shift = road.lane_center_l(area.lane()) - area.l_center();
  box.l_band = planning::Interval{area.l_min() + shift, area.l_max() + shift};
  box.t = p.t;
  box.v = p.v;
  if (area.speed_range_extended() && p.v.lo <= p.v.hi)  // a slow ego's area starts below the grid
    box.v.lo = std::min(p.v.lo, area.params().v_min);
  box.s_count = p.s_count;
  box.min_s_length = p.min_s_length;
  box.velocity_keeping_sample = p.velocity_keeping_sample;
  const guidance::GuidanceArea* a = &area;
  box.s_interval = [a](double t, double v) {
    const guidance::SInterval iv = a->interval(t, v);
    if (iv.empty()) return planning::Interval{1.0, 0.0};
    return planning::Interval{iv.lo, iv.hi};
  };
  return box;
}
}  // namespace

GuidanceRegion::GuidanceRegion(const guidance::GuidanceArea& area, const planning::RoadGeometry& road,
                               const GuidanceRegionParams& params)
    : box_(box_params(area, road, params)) {}

bool GuidanceRegion::is_excluded(double t, double s, double l, double v) const {
  for (const planning::EndState& e : excluded_)
    if (e.t == t && e.s == s && e.l == l && e.v == v) return true;
  return false;
}

void GuidanceRegion::sample(const planning::PlanningContext& ctx, std::vector<planning::EndStateSample>& out) const {
  box_.sample(ctx, out);
  if (excluded_.empty()) return;
  out.erase(std::remove_if(out.begin(), out.end(),
                           [this](const planning::EndStateSample& e) { return is_excluded(e.t, e.s, e.l, e.v); }),
            out.end());
}

bool GuidanceRegion::contains(double t, double s, double l, double v) const {
  return box_.contains(t, s, l, v) && !is_excluded(t, s, l, v);
}

}  // namespace lgl::agents
