#include "lgl/agents/kinematics_observation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "lgl/util/error.hpp"

namespace lgl::agents {
namespace {

// HighwayEnv's utils.lmap, same operation order: y0 + (v - x0) * (y1 - y0) / (x1 - x0).
double lmap(double v, double x0, double x1, double y0, double y1) {
  return y0 + (v - x0) * (y1 - y0) / (x1 - x0);
}

bool finite(const KinematicsVehicle& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.speed) && std::isfinite(v.heading);
}

struct Candidate {
  double abs_dx;
  std::size_t index;  // position in `others`: the tie-break (Python's sort is stable)
};

}  // namespace

void kinematics_observation(const KinematicsVehicle& ego, std::span<const KinematicsVehicle> others,
                            int lanes_count, const KinematicsParams& p, std::span<float> out) {
  if (p.vehicles_count < 1) throw InputError("kinematics observation: vehicles_count must be >= 1");
  if (out.size() != kinematics_size(p))
    throw InputError("kinematics observation: output has " + std::to_string(out.size()) +
                     " floats, expected " + std::to_string(kinematics_size(p)));
  if (lanes_count < 1) throw InputError("kinematics observation: lanes_count must be >= 1");
  if (!finite(ego)) throw InputError("kinematics observation: ego state is not finite");

  const double y_range = p.lane_width * lanes_count;
  auto normalise = [&](double f, double range) {
    const double n = lmap(f, -range, range, -1.0, 1.0);
    return p.clip ? std::clamp(n, -1.0, 1.0) : n;
  };
  auto write_row = [&](std::size_t row, double x, double y, double vx, double vy) {
    float* r = out.data() + row * kKinematicsFeatures;
    r[0] = 1.0f;  // presence is never normalised
    r[1] = static_cast<float>(normalise(x, p.x_range));
    r[2] = static_cast<float>(normalise(y, y_range));
    r[3] = static_cast<float>(normalise(vx, p.v_range));
    r[4] = static_cast<float>(normalise(vy, p.v_range));
  };

  std::fill(out.begin(), out.end(), 0.0f);
  const double ego_vx = ego.speed * std::cos(ego.heading);
  const double ego_vy = ego.speed * std::sin(ego.heading);
  write_row(0, ego.x, ego.y, ego_vx, ego_vy);

  // close_objects_to(ego, 200, count - 1, see_behind = False, sort = True).
  const auto wanted = static_cast<std::size_t>(p.vehicles_count - 1);
  if (wanted == 0) return;
  std::array<Candidate, 64> small{};
  std::vector<Candidate> large;
  std::size_t n = 0;
  const bool use_small = others.size() <= small.size();
  if (!use_small) large.resize(others.size());
  Candidate* cand = use_small ? small.data() : large.data();
  for (std::size_t i = 0; i < others.size(); ++i) {
    const KinematicsVehicle& o = others[i];
    if (!finite(o))
      throw InputError("kinematics observation: vehicle " + std::to_string(i) + " state is not finite");
    const double dx = o.x - ego.x;  // lane distance on a straight road
    const double dist = std::hypot(dx, o.y - ego.y);
    if (dist < p.perception_distance && dx > p.behind_limit) cand[n++] = {std::abs(dx), i};
  }
  // Insertion sort: stable like Python's sort, and allocation-free (std::stable_sort may allocate).
  for (std::size_t i = 1; i < n; ++i) {
    const Candidate c = cand[i];
    std::size_t j = i;
    for (; j > 0 && c.abs_dx < cand[j - 1].abs_dx; --j) cand[j] = cand[j - 1];
    cand[j] = c;
  }
  const std::size_t rows = std::min(n, wanted);
  for (std::size_t k = 0; k < rows; ++k) {
    const KinematicsVehicle& o = others[cand[k].index];
    write_row(k + 1, o.x - ego.x, o.y - ego.y, o.speed * std::cos(o.heading) - ego_vx,
              o.speed * std::sin(o.heading) - ego_vy);
  }
}

std::vector<float> kinematics_observation(const KinematicsVehicle& ego,
                                          std::span<const KinematicsVehicle> others, int lanes_count,
                                          const KinematicsParams& p) {
  std::vector<float> out(kinematics_size(p));
  kinematics_observation(ego, others, lanes_count, p, out);
  return out;
}

}  // namespace lgl::agents
