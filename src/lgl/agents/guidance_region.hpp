// Adaptor from a guidance::GuidanceArea to the planner's SamplingRegion (keeps planning free of guidance).
#pragma once

#include <vector>

#include "lgl/guidance/area.hpp"
#include "lgl/planning/frenet.hpp"
#include "lgl/planning/sampling_region.hpp"

namespace lgl::agents {

/// How the lattice samples end states inside a guidance area. Defaults: twice as dense in T and v as
/// the authors' LGL lattice (prototype §4.3: T in {1, 2, 3, 4} s, v in {15, 20, 25, 30} m/s): T in
/// {1, 1.5, .., 4} s, v in {15, 17.5, .., 30} m/s, because the areas are often narrow (over seeds 1-10
/// fallback cycles 134 -> 120 per episode, lane changes 21 -> 31, R0 frames 0 both; historical, measured
/// with `scripts/episodes lgl 1.0 10` on the agent of that time, docs/agents.md). 7 s-values per cell
/// inside the area's interval, cells shorter than 2 m (DISTANCE_TOLERANCE) dropped (0.5 m: R0 frames).
struct GuidanceRegionParams {
  planning::Grid t{1.0, 4.0, 7};   ///< manoeuvre durations [s]
  planning::Grid v{15.0, 30.0, 7}; ///< target speeds [m/s]
  int s_count = 7;                 ///< s samples per (t, v) cell
  double min_s_length = 2.0;       ///< drop cells whose clipped s-interval is shorter [m]
  bool velocity_keeping_sample = true;  ///< also the cell's velocity-keeping end s (SltvBoxParams)
};

/// The planner's view of a guidance area: the target lane's L band (converted from the road's
/// y to the planner's Frenet l = y + lane_width/2), and s-intervals from GuidanceArea::interval
/// (the area's tau = the manoeuvre duration: the area must have been computed at plan time).
/// The region holds a reference to `area`, which must outlive it. (An S-L-T-V box: the planner's own
/// SltvBoxRegion with the area's intervals as its callback, so planning stays free of guidance.)
[[nodiscard]] planning::SltvBoxRegion guidance_region(const guidance::GuidanceArea& area,
                                                      const planning::RoadGeometry& road,
                                                      const GuidanceRegionParams& params = {});

}  // namespace lgl::agents
