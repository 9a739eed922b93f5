#include "lgl/agents/guidance_region.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace lgl::agents {

planning::SltvBoxRegion guidance_region(const guidance::GuidanceArea& area, const planning::RoadGeometry& road,
                                        const GuidanceRegionParams& p) {
  planning::SltvBoxParams box;
  // The area's l is the road's y (lane k centre at k * lane_width); the planner's l is y + w/2.
  const double shift = road.lane_center_l(area.lane()) - area.l_center();
  box.l_band = planning::Interval{area.l_min() + shift, area.l_max() + shift};
  box.t = p.t;
  box.v = p.v;
  // An area of a slow ego (or one behind a near stopped car) starts below the grid: extend the grid
  // downwards with its own spacing, so that the configured speeds stay nodes (a one-speed grid gets the
  // area's lowest speed as a second node).
  const double v_lo = area.params().v_min;
  if (area.speed_range_extended() && p.v.lo <= p.v.hi && v_lo < p.v.lo) {
    if (p.v.count <= 1 || !(p.v.hi > p.v.lo)) {
      box.v = {v_lo, p.v.lo, 2};
    } else {
      const double step = (p.v.hi - p.v.lo) / (p.v.count - 1);
      const int below = static_cast<int>(std::ceil((p.v.lo - v_lo) / step - 1e-9));
      box.v = {p.v.lo - below * step, p.v.hi, p.v.count + below};  // a node under v_lo finds no interval
    }
  }
  box.s_count = p.s_count;
  box.min_s_length = p.min_s_length;
  box.velocity_keeping_sample = p.velocity_keeping_sample;
  const guidance::GuidanceArea* a = &area;
  box.s_interval = [a](double t, double v) {
    const guidance::SInterval iv = a->interval(t, v);
    if (iv.empty()) return planning::Interval{1.0, 0.0};
    return planning::Interval{iv.lo, iv.hi};
  };
  return planning::SltvBoxRegion(std::move(box));
}

}  // namespace lgl::agents
