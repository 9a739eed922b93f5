// Shared helpers of the reasoning tests: random instances, preference files, problem conversion.
#pragma once

#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "lgl/htsl/model.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "oracle.hpp"

namespace testutil {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Pf1..Pf5 from data/preferences (k in 1..5).
inline std::vector<lgl::htsl::Preference> paper_preference(int k) {
  const std::string path = std::string(LGL_DATA_DIR) + "/preferences/pf" + std::to_string(k) + ".pref";
  return lgl::htsl::parse_preferences(read_text(path), path);
}

inline lgl::htsl::FormulaPtr default_phi() { return lgl::reasoning::overtake_all_goal()->children.at(0); }

/// A random observed scene (2-4 lanes, up to `max_others` selected other cars), as a logical snapshot.
inline lgl::htsl::Scenario random_snapshot(std::mt19937_64& rng, int max_others, int min_lanes = 2, int max_lanes = 4) {
  std::uniform_int_distribution<int> lanes_d(min_lanes, max_lanes);
  const int lanes = lanes_d(rng);
  std::uniform_int_distribution<int> lane_d(0, lanes - 1);
  std::uniform_real_distribution<double> s_d(-35.0, 70.0), v_d(15.0, 35.0), len_d(4.0, 6.0);
  std::vector<lgl::htsl::Car> cars;
  cars.push_back({"ego", lane_d(rng), 0.0, std::uniform_real_distribution<double>(20.0, 30.0)(rng), 5.0});
  const int count = std::uniform_int_distribution<int>(0, 2 * max_others)(rng);
  for (int i = 0; i < count; ++i) cars.push_back({fmt::format("c{}", i), lane_d(rng), s_d(rng), v_d(rng), len_d(rng)});
  auto sel = lgl::htsl::select_cars(cars, lanes);
  if (static_cast<int>(sel.size()) > max_others + 1) sel.resize(max_others + 1);
  return lgl::htsl::make_snapshot(sel, lanes, lgl::htsl::RssParams{});
}

inline lgl::reasoning::ReasoningProblem to_problem(const oracle::Problem& p) {
  lgl::reasoning::ReasoningProblem rp;
  rp.snapshot = p.s0;
  auto f = std::make_shared<lgl::htsl::Formula>();
  f->op = lgl::htsl::Formula::Op::kFinally;
  f->children.push_back(p.goal_phi);
  rp.goal = f;
  rp.preferences = p.prefs;
  rp.predictions = p.pred;
  return rp;
}

}  // namespace testutil
