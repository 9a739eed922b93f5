// Test helper: a guidance area from observed cars (ego first) and the classes D(car i, ego) of an S1.
#pragma once

#include <string>
#include <vector>

#include "lgl/guidance/area.hpp"

namespace guidance_test {

/// S1 over cars with the given lanes and D(car i, ego) for i >= 1; other pairs 0 (they do not
/// matter for the ego's area).
inline lgl::htsl::LogicalState make_s1(const std::vector<int>& lanes, const std::vector<int>& d_to_ego) {
  lgl::htsl::LogicalState s;
  s.lane = lanes;
  s.dist.assign(lanes.size() * lanes.size(), 0);
  for (std::size_t i = 1; i < lanes.size(); ++i) s.set_d(i, 0, d_to_ego[i - 1]);
  return s;
}

inline std::vector<std::string> ids_of(const std::vector<lgl::htsl::Car>& cars) {
  std::vector<std::string> ids;
  for (const lgl::htsl::Car& c : cars) ids.push_back(c.id);
  return ids;
}

/// The area of the S1 in which the ego moves to `ego_lane`, the other cars keep their lanes and
/// D(car i, ego) = d[i - 1], observed at `origin` [s], default RssParams.
inline lgl::guidance::GuidanceArea area_from_classes(const std::vector<lgl::htsl::Car>& cars,
                                                     const std::vector<int>& d, int ego_lane, double origin,
                                                     const lgl::guidance::GuidanceParams& params) {
  std::vector<int> lanes;
  for (const lgl::htsl::Car& c : cars) lanes.push_back(c.lane);
  lanes[0] = ego_lane;
  const auto ids = ids_of(cars);
  return lgl::guidance::compute_area(cars, ids, make_s1(lanes, d), origin, lgl::htsl::RssParams{}, params);
}

}  // namespace guidance_test
