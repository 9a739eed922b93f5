// The HTSL abstract model: road, cars, RSS distance classes, logical snapshots and scenarios.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lgl::htsl {

/// The id of the ego car in every snapshot, formula and JSON document.
inline constexpr std::string_view kEgo = "ego";

/// RSS longitudinal parameters (paper eq. 7); defaults are those of the paper's experiment code.
struct RssParams {
  double rho = 0.1;          ///< response time [s]
  double a_accel = 5.0;      ///< a1: rear car's maximum acceleration during rho [m/s^2]
  double a_brake_min = 5.0;  ///< a2: rear car's minimum braking [m/s^2]
  double a_brake_max = 5.0;  ///< a3: front car's maximum braking [m/s^2]
};

/// Throws std::invalid_argument naming the field if a parameter is not finite or not positive
/// (rho may be 0).
void validate(const RssParams& params);

/// A car as observed on a straight multi-lane road (Frenet s along the road).
struct Car {
  std::string id;       ///< unique id; "ego" for the ego car
  int lane = 0;         ///< lane index, 0 = leftmost
  double s = 0.0;       ///< longitudinal centre position [m]
  double v = 0.0;       ///< longitudinal speed [m/s]
  double length = 5.0;  ///< [m]
};

/// RSS safe longitudinal distance of `rear` behind `front` (eq. 7), clipped at 0 [m].
/// Pure function of the two speeds [m/s].
double rss_distance(double v_front, double v_rear, const RssParams& params);

/// Distance class D(c1, c2) in -2..2 (Def. 2 with the spec's boundaries); D > 0: c1 ahead of c2.
int distance_class(const Car& c1, const Car& c2, const RssParams& params);

/// Which cars the reasoning takes into account (spec "Road, cars, lanes").
struct SelectionParams {
  double front_range = 150.0;  ///< nearest car ahead on a lane other than the ego's, inclusive [m]
  double rear_range = 30.0;    ///< nearest car behind on every lane, inclusive [m]
};

/// Largest v of a car [m/s] select_cars and make_snapshot take (from 0: eq. 7 assumes driving forward):
/// beyond it the RSS distance loses its terms to rounding (at 1e150 m/s it cancels to 0); `lgl reason`
/// takes 0..100 as well.
inline constexpr double kMaxCarSpeed = 100.0;

/// True if `id` holds a control character (below 0x20, or 0x7f): not allowed in a car id (it would end a
/// line of `--print-program`'s legend or of a trace).
bool has_control_characters(std::string_view id);

/// The ego (first) plus, per lane, the nearest car ahead and the nearest behind within range,
/// ordered by lane then ahead-before-behind. Of two cars equally near, the earlier one in `cars` is kept
/// (the spec leaves it open), so the choice depends on the input's order. Throws std::invalid_argument if
/// there is no ego car, a duplicate id, a control character in an id, a lane outside 0..num_lanes-1, a
/// non-finite s, v or length, a length <= 0 or v outside 0..kMaxCarSpeed.
std::vector<Car> select_cars(const std::vector<Car>& cars, int num_lanes, const SelectionParams& params = {});

/// The five HTSL actions, in the fixed order used for deterministic enumeration.
enum class Action : std::uint8_t { kKeep, kIncDist, kDecDist, kCutLeft, kCutRight };
inline constexpr std::array<Action, 5> kAllActions = {Action::kKeep, Action::kIncDist, Action::kDecDist,
                                                      Action::kCutLeft, Action::kCutRight};
std::string_view to_string(Action action);
/// Parses "keep", "inc_dist", "dec_dist", "cut_left", "cut_right".
std::optional<Action> parse_action(std::string_view name);

/// Lanes and distance classes of the cars at one step. Cars are indexed as in the owning
/// Scenario::cars (index 0 is the ego).
struct LogicalState {
  std::vector<int> lane;         ///< lane per car
  std::vector<std::int8_t> dist; ///< row-major N x N, dist[i*N+j] = D(car i, car j)

  int d(std::size_t i, std::size_t j) const { return dist[i * lane.size() + j]; }
  void set_d(std::size_t i, std::size_t j, int value) {
    dist[i * lane.size() + j] = static_cast<std::int8_t>(value);
    dist[j * lane.size() + i] = static_cast<std::int8_t>(-value);
  }
  bool operator==(const LogicalState&) const = default;
};

/// Most lanes a road of the logical model may have (files and JSON inputs are checked against it).
inline constexpr int kMaxLanes = 16;

/// A logical scenario S_0, A_0, S_1, ..., S_n over a fixed set of cars and lanes.
/// A single logical snapshot is a scenario with one state and no actions.
struct Scenario {
  int num_lanes = 0;
  std::vector<std::string> cars;               ///< cars[0] == "ego"
  std::vector<LogicalState> states;            ///< S_0 .. S_n
  std::vector<std::vector<Action>> actions;    ///< actions[i][car] = A_i(car), size n

  std::size_t length() const { return states.empty() ? 0 : states.size() - 1; }
  /// Index of a car id, or std::nullopt.
  std::optional<std::size_t> car_index(std::string_view id) const;
};

/// The logical snapshot S_0 of observed cars (as returned by select_cars: ego first).
Scenario make_snapshot(const std::vector<Car>& selected, int num_lanes, const RssParams& params);

/// Throws std::invalid_argument naming the problem if the scenario is ill-formed: no ego at index 0,
/// duplicate ids, lane out of range, a class outside -2..2, D(i,j) != -D(j,i), D(i,i) != 0,
/// or actions/states sizes that disagree.
void validate(const Scenario& scenario);

}  // namespace lgl::htsl
