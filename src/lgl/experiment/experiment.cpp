#include "lgl/experiment/experiment.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstring>
#include <limits>
#include <type_traits>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "lgl/agents/lgl_agent.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/util/clock.hpp"
#include "lgl/util/command.hpp"
#include "lgl/util/decimal.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"
#include "lgl/util/json.hpp"
#include "lgl/util/version.hpp"
#include "lgl/util/yaml.hpp"

namespace lgl::experiment {
namespace fs = std::filesystem;

const char* to_string(Study study) { return study == Study::kTable1 ? "table1" : "preferences"; }

ExperimentConfig default_config(Study study) {
  ExperimentConfig c;
  c.study = study;
  if (study == Study::kPreferences) {
    c.agents = {"lgl"};
    c.densities = {1.0};
    c.episodes = 10;
    c.out_dir = "out/preferences";
  }
  return c;
}

namespace {

// In Table I's row order (agent_rank).
const std::vector<std::string>& known_agents() {
  static const std::vector<std::string> k{"lgl", "lattice", "dqn", "idm-mobil"};
  return k;
}

// Throws InputError "<where>: unknown agent '<name>' (expected ...)" unless the runner has that agent.
void check_known_agent(const std::string& name, const std::string& where) {
  if (std::find(known_agents().begin(), known_agents().end(), name) == known_agents().end())
    throw InputError(fmt::format("{}: unknown agent '{}' (expected lgl, lattice, idm-mobil or dqn)", where, name));
}

template <class T>
std::vector<T> yaml_list(const YAML::Node& n, const std::string& where, const char* what) {
  if (!n.IsSequence()) throw InputError(fmt::format("{}: expected a list of {}", where, what));
  std::vector<T> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(yaml_scalar<T>(n[i], fmt::format("{}[{}]", where, i), what));
  return out;
}

// Shortest round-trip, so that no two densities share a model ("{:.1f}" gave 0.25 the model of 0.2); 1.0 and 0.5
// keep the names the models have.
std::string density_text(double d) { return round_trip_text(d); }

std::string replace_all(std::string s, std::string_view from, std::string_view to) {
  for (std::size_t pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size()))
    s.replace(pos, from.size(), to);
  return s;
}

std::string dqn_model_for(const ExperimentConfig& c, double density) {
  return replace_all(c.dqn_model, "{density}", density_text(density));
}

// Absolute, so that the program checked is the program run: a name without a slash ("lgl-dqn") was checked
// as ./lgl-dqn by access() but looked up on PATH by the shell that ran it. PATH is never searched.
fs::path dqn_binary_of(const ExperimentConfig& c) {
  std::error_code ec;
  if (!c.dqn_binary.empty()) {
    const fs::path p = fs::absolute(c.dqn_binary, ec);
    return ec ? fs::path(".") / c.dqn_binary : p;
  }
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path("./lgl-dqn") : self.parent_path() / "lgl-dqn";
}

}  // namespace

ExperimentConfig load_config(const std::string& path, ExperimentConfig c, FieldNames* names) {
  const YAML::Node root = parse_yaml(read_file(path), path);
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw InputError(fmt::format("{}: expected a mapping of keys", path));
  FieldNames file_names;
  // A relative path in the file is relative to the file's folder, so that a config works from any working
  // directory (config/experiment_preferences.yaml's data/preferences did only from the repository root). Not
  // normalised: "config/../data" is where the kernel finds it also when "config" is a link. "" stays empty.
  const fs::path folder = fs::path(path).parent_path();
  const auto beside_config = [&folder](const std::string& p) {
    return p.empty() || fs::path(p).is_absolute() ? p : (folder / p).string();
  };
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    const std::string where = fmt::format("{}: {}", path, key);
    file_names[key] = where;
    if (key == "agents") c.agents = yaml_list<std::string>(v, where, "agent names");
    else if (key == "densities") c.densities = yaml_list<double>(v, where, "numbers");
    else if (key == "episodes") c.episodes = yaml_scalar<int>(v, where, "an integer");
    else if (key == "first_seed") c.first_seed = yaml_scalar<std::uint64_t>(v, where, "a non-negative integer");
    else if (key == "duration") c.duration = yaml_scalar<double>(v, where, "a number [s]");
    else if (key == "out_dir") c.out_dir = beside_config(yaml_scalar<std::string>(v, where, "a path"));
    else if (key == "jobs") c.jobs = yaml_scalar<int>(v, where, "an integer");
    else if (key == "horizon") c.horizon = yaml_scalar<int>(v, where, "an integer");
    else if (key == "time_budget") c.time_budget = yaml_scalar<double>(v, where, "a number [s]");
    else if (key == "w3") c.w3 = yaml_scalar<double>(v, where, "a number");
    else if (key == "preferences") c.preferences = yaml_list<std::string>(v, where, "preference names");
    else if (key == "preferences_dir") c.preferences_dir = beside_config(yaml_scalar<std::string>(v, where, "a path"));
    else if (key == "dqn_binary") c.dqn_binary = beside_config(yaml_scalar<std::string>(v, where, "a path"));
    else if (key == "dqn_model") c.dqn_model = beside_config(yaml_scalar<std::string>(v, where, "a path"));
    else throw InputError(fmt::format("{}: unknown key '{}'", path, key));
  }
  // The ranges (and the whole-plan bound) are the merged config's: a caller with `names` applies its flags
  // first and validates once, so a flag can replace a file's bad value (`jobs: 0` with --jobs 1).
  if (names) {
    for (auto& [key, where] : file_names) (*names)[key] = std::move(where);
  } else {
    validate(c, file_names);
  }
  return c;
}

void validate(const ExperimentConfig& c, const FieldNames& names) {
  const auto name = [&names](const std::string& key) {
    const auto it = names.find(key);
    return it == names.end() ? key : it->second;
  };
  if (c.agents.empty()) throw InputError(name("agents") + ": empty list");
  std::set<std::string> seen;
  for (const std::string& a : c.agents) {
    check_known_agent(a, name("agents"));
    if (!seen.insert(a).second) throw InputError(fmt::format("{}: '{}' listed twice", name("agents"), a));
  }
  if (c.densities.empty()) throw InputError(name("densities") + ": empty list");
  for (std::size_t i = 0; i < c.densities.size(); ++i) {
    const double d = c.densities[i];
    if (!(d >= sim::kMinDensity && d <= sim::kMaxDensity))  // the simulator's range, checked before any episode
      throw InputError(fmt::format("{}[{}]: must be in [{}, {}], got {}", name("densities"), i, sim::kMinDensity,
                                   sim::kMaxDensity, d));
    for (std::size_t j = 0; j < i; ++j)
      if (c.densities[j] == d) throw InputError(fmt::format("{}: {} listed twice", name("densities"), d));
  }
  // The episodes are planned in memory up front (one spec each) and the largest study is 64 per group: a
  // million per group, and over the whole plan (below), is far beyond any use and keeps the plan small;
  // 2^31-1 ended in std::bad_alloc.
  constexpr int kMaxEpisodes = 1000000;
  if (c.episodes < 1 || c.episodes > kMaxEpisodes)
    throw InputError(fmt::format("{}: must be in 1..{}, got {}", name("episodes"), kMaxEpisodes, c.episodes));
  if (!std::isfinite(c.duration) || c.duration < 0.1 || c.duration > kMaxEpisodeDuration)
    throw InputError(fmt::format("{}: must be in [0.1, {}] [s], got {}", name("duration"), kMaxEpisodeDuration, c.duration));
  if (c.jobs < 1 || c.jobs > 64) throw InputError(fmt::format("{}: must be in 1..64, got {}", name("jobs"), c.jobs));
  reasoning::ReasoningParams rp;  // horizon, time_budget and w3 as the reasoner checks them, under this file's keys
  rp.horizon = c.horizon;
  rp.time_budget = c.time_budget;
  rp.w3 = c.w3;
  const std::string horizon = name("horizon"), time_budget = name("time_budget"), w3 = name("w3");
  reasoning::validate(rp, {horizon.c_str(), time_budget.c_str(), "w1", "w2", w3.c_str()});
  if (c.first_seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max() - c.episodes))
    throw InputError(fmt::format("{}: first_seed + episodes must stay below 2^63, got {}", name("first_seed"), c.first_seed));
  if (c.out_dir.empty()) throw InputError(name("out_dir") + ": empty");
  if (c.study == Study::kPreferences) {
    if (c.preferences.empty()) throw InputError(name("preferences") + ": empty list");
    std::set<std::string> seen_sets;
    for (const std::string& p : c.preferences) {
      if (p.empty() || p.find('/') != std::string::npos || p.find(',') != std::string::npos)
        throw InputError(fmt::format("{}: bad name '{}' (a file stem in {}, or 'none')", name("preferences"), p, c.preferences_dir));
      if (!seen_sets.insert(p).second) throw InputError(fmt::format("{}: '{}' listed twice", name("preferences"), p));
    }
    for (const std::string& a : c.agents)
      if (a != "lgl") throw InputError(fmt::format("{}: the preference study runs lgl only, got '{}'", name("agents"), a));
  }
  // The same bound for the whole plan: a million per group times many agents, densities and sets is as big.
  const std::size_t groups = c.agents.size() * c.densities.size() * (c.study == Study::kPreferences ? c.preferences.size() : 1);
  if (groups * static_cast<std::size_t>(c.episodes) > static_cast<std::size_t>(kMaxEpisodes))
    throw InputError(fmt::format("{}: {} per group times {} groups (agents x densities{}) is more than {} episodes",
                                 name("episodes"), c.episodes, groups, c.study == Study::kPreferences ? " x preference sets" : "",
                                 kMaxEpisodes));
}

std::vector<EpisodeSpec> plan_episodes(const ExperimentConfig& c) {
  const std::vector<std::string> prefs =
      c.study == Study::kPreferences ? c.preferences : std::vector<std::string>{"none"};
  std::vector<EpisodeSpec> out;
  for (const std::string& agent : c.agents)
    for (double density : c.densities)
      for (const std::string& pref : prefs)
        for (int i = 0; i < c.episodes; ++i)
          out.push_back({agent, pref, density, c.first_seed + static_cast<std::uint64_t>(i), c.duration});
  return out;
}

namespace {

// The whole file; InputError naming what it is and its path if it cannot be read.
std::string read_text(const fs::path& path, const char* what, std::size_t max_bytes = kMaxInputBytes) {
  try {
    return read_file(path.string(), max_bytes);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", what, e.what()));
  }
}

}  // namespace

// The row fields' version (see fingerprint).
constexpr int kRowFormat = 3;
// The header key naming the lgl that started a results file (lgl::version_text), to trace a file to its code.
constexpr const char* kVersionKey = "lgl_version";

nlohmann::json fingerprint(const ExperimentConfig& c) {
  // row_format 2: every row's fields from the simulator's metrics (DQN rows from lgl-dqn --row-json; before,
  // DQN rows lacked lane shares and directions); 3: the pull-out overtakes added. Files of an older format are
  // not resumed.
  nlohmann::json fp{{"study", to_string(c.study)}, {"row_format", kRowFormat}, {"duration", c.duration}, {"horizon", c.horizon},
                    {"time_budget", c.time_budget}, {"w3", c.w3}, {"dqn_model", c.dqn_model}};
  if (c.study == Study::kPreferences) {
    // The preference texts themselves: an edited .pref file must not be mixed with rows of the old one.
    nlohmann::json texts = nlohmann::json::object();
    for (const std::string& name : c.preferences) {
      if (name == "none") continue;
      texts[name] = read_text(fs::path(c.preferences_dir) / (name + ".pref"), "preferences");
    }
    fp["preferences"] = texts;
  }
  return fp;
}

// ----------------------------------------------------------------------------------------------------
// Rows

EpisodeRow make_row(const agents::EpisodeResult& r, const EpisodeSpec& spec, double wall_time) {
  const sim::EpisodeMetrics& m = r.metrics;
  EpisodeRow row;
  row.agent = spec.agent;
  row.preference = spec.preference;
  row.density = spec.density;
  row.seed = spec.seed;
  row.sim_time = m.time;
  row.frames = m.frames;
  row.mean_speed = m.mean_speed;
  if (std::isfinite(m.min_ttc_front)) row.min_ttc_front = m.min_ttc_front;
  if (std::isfinite(m.min_ttc_rear)) row.min_ttc_rear = m.min_ttc_rear;
  row.crashed = m.crashed;
  row.success = m.success;
  row.lane_changes = m.lane_changes;
  row.overtakes_left = m.overtakes_left;
  row.overtakes_right = m.overtakes_right;
  row.pull_out_overtakes_left = m.pull_out_overtakes_left;
  row.pull_out_overtakes_right = m.pull_out_overtakes_right;
  row.lane_time_share = m.lane_time_share;
  row.sandwiched_time = m.sandwiched_time;
  row.rss_violation_frames = m.rss_violation_frames;
  row.fallback_cycles = r.counters.fallback_cycles;
  row.lane_changes_left = m.lane_changes_left;
  row.lane_changes_right = m.lane_changes_right;
  if (!m.lane_time_share.empty()) {
    row.mean_lane = 0.0;  // over frames, as the shares
    for (std::size_t l = 0; l < m.lane_time_share.size(); ++l) row.mean_lane += static_cast<double>(l) * m.lane_time_share[l];
  }
  row.wall_time = wall_time;
  return row;
}

nlohmann::json to_json(const EpisodeRow& r) {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  return {{"agent", r.agent},
          {"preference", r.preference},
          {"density", r.density},
          {"seed", r.seed},
          {"sim_time", r.sim_time},
          {"frames", r.frames},
          {"mean_speed", r.mean_speed},
          {"min_ttc_front", opt(r.min_ttc_front)},
          {"min_ttc_rear", opt(r.min_ttc_rear)},
          {"crashed", r.crashed},
          {"success", r.success},
          {"lane_changes", r.lane_changes},
          {"overtakes_left", r.overtakes_left},
          {"overtakes_right", r.overtakes_right},
          {"pull_out_overtakes_left", r.pull_out_overtakes_left},
          {"pull_out_overtakes_right", r.pull_out_overtakes_right},
          {"lane_time_share", r.lane_time_share},
          {"sandwiched_time", opt(r.sandwiched_time)},
          {"rss_violation_frames", r.rss_violation_frames},
          {"lane_changes_left", r.lane_changes_left},
          {"lane_changes_right", r.lane_changes_right},
          {"mean_lane", r.mean_lane},
          {"fallback_cycles", r.fallback_cycles},
          {"wall_time", r.wall_time}};
}

EpisodeRow row_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(fmt::format("{}: expected a JSON object", where));
  static const nlohmann::json known = to_json(EpisodeRow{});  // the fields a row has
  for (const auto& [key, value] : j.items())
    if (!known.contains(key)) throw InputError(fmt::format("{}: unknown field '{}'", where, key));
  auto field = [&](const char* key) -> const nlohmann::json& {
    const auto it = j.find(key);
    if (it == j.end()) throw InputError(fmt::format("{}: missing field '{}'", where, key));
    return *it;
  };
  auto get = [&](const char* key, auto& out, bool (nlohmann::json::*is)() const noexcept, const char* what) {
    const nlohmann::json& v = field(key);
    if (!(v.*is)()) throw InputError(fmt::format("{}: field '{}': expected {}", where, key, what));
    using T = std::decay_t<decltype(out)>;
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, std::uint64_t>) {
      // get<int>() would wrap 4294967297 to 1
      const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                                               : v.get<std::int64_t>() >= std::numeric_limits<T>::min() &&
                                                     v.get<std::int64_t>() <= std::numeric_limits<T>::max();
      if (!fits) throw InputError(fmt::format("{}: field '{}': integer out of range", where, key));
    }
    out = v.get<T>();
  };
  auto get_opt = [&](const char* key, std::optional<double>& out) {
    const nlohmann::json& v = field(key);
    if (v.is_null()) out.reset();
    else if (v.is_number()) out = v.get<double>();
    else throw InputError(fmt::format("{}: field '{}': expected a number or null", where, key));
  };
  EpisodeRow r;
  get("agent", r.agent, &nlohmann::json::is_string, "a string");
  check_known_agent(r.agent, where + ": field 'agent'");
  get("preference", r.preference, &nlohmann::json::is_string, "a string");
  get("density", r.density, &nlohmann::json::is_number, "a number");
  get("seed", r.seed, &nlohmann::json::is_number_unsigned, "a non-negative integer");
  get("sim_time", r.sim_time, &nlohmann::json::is_number, "a number");
  get("frames", r.frames, &nlohmann::json::is_number_integer, "an integer");
  get("mean_speed", r.mean_speed, &nlohmann::json::is_number, "a number");
  get_opt("min_ttc_front", r.min_ttc_front);
  get_opt("min_ttc_rear", r.min_ttc_rear);
  get("crashed", r.crashed, &nlohmann::json::is_boolean, "true or false");
  get("success", r.success, &nlohmann::json::is_boolean, "true or false");
  get("lane_changes", r.lane_changes, &nlohmann::json::is_number_integer, "an integer");
  get("overtakes_left", r.overtakes_left, &nlohmann::json::is_number_integer, "an integer");
  get("overtakes_right", r.overtakes_right, &nlohmann::json::is_number_integer, "an integer");
  get("pull_out_overtakes_left", r.pull_out_overtakes_left, &nlohmann::json::is_number_integer, "an integer");
  get("pull_out_overtakes_right", r.pull_out_overtakes_right, &nlohmann::json::is_number_integer, "an integer");
  const nlohmann::json& share = field("lane_time_share");
  if (!share.is_array()) throw InputError(fmt::format("{}: field 'lane_time_share': expected a list", where));
  for (const auto& s : share) {
    if (!s.is_number()) throw InputError(fmt::format("{}: field 'lane_time_share': expected numbers", where));
    r.lane_time_share.push_back(s.get<double>());
  }
  get_opt("sandwiched_time", r.sandwiched_time);
  get("rss_violation_frames", r.rss_violation_frames, &nlohmann::json::is_number_integer, "an integer");
  get("lane_changes_left", r.lane_changes_left, &nlohmann::json::is_number_integer, "an integer");
  get("lane_changes_right", r.lane_changes_right, &nlohmann::json::is_number_integer, "an integer");
  get("mean_lane", r.mean_lane, &nlohmann::json::is_number, "a number");
  get("fallback_cycles", r.fallback_cycles, &nlohmann::json::is_number_integer, "an integer");
  get("wall_time", r.wall_time, &nlohmann::json::is_number, "a number");
  // Values no episode can have (a hand-edited or foreign file): the tables would print them as measured.
  auto bad = [&](const char* key, const char* why) { throw InputError(fmt::format("{}: field '{}': {}", where, key, why)); };
  if (!std::isfinite(r.density) || !(r.density > 0)) bad("density", "must be > 0");
  if (!std::isfinite(r.sim_time) || r.sim_time < 0) bad("sim_time", "must be >= 0 [s]");
  if (r.frames < 0) bad("frames", "must be >= 0");
  if (!std::isfinite(r.mean_speed) || std::abs(r.mean_speed) > 1000) bad("mean_speed", "must be within ±1000 [m/s]");
  for (const auto& [key, ttc] : {std::pair{"min_ttc_front", r.min_ttc_front}, std::pair{"min_ttc_rear", r.min_ttc_rear}})
    if (ttc && !(*ttc >= 0)) bad(key, "must be >= 0 [s] or null");
  for (const auto& [key, n] : {std::pair{"lane_changes", r.lane_changes}, std::pair{"overtakes_left", r.overtakes_left},
                               std::pair{"overtakes_right", r.overtakes_right},
                               std::pair{"rss_violation_frames", r.rss_violation_frames}})
    if (n < 0) bad(key, "must be >= 0");
  if (r.pull_out_overtakes_left < 0 || r.pull_out_overtakes_left > r.overtakes_left)
    bad("pull_out_overtakes_left", "must be in 0..overtakes_left");
  if (r.pull_out_overtakes_right < 0 || r.pull_out_overtakes_right > r.overtakes_right)
    bad("pull_out_overtakes_right", "must be in 0..overtakes_right");
  if (r.fallback_cycles < 0) bad("fallback_cycles", "must be >= 0");
  if (r.lane_changes_left < -1 || r.lane_changes_right < -1) bad("lane_changes_left/right", "must be >= -1");
  for (double s : r.lane_time_share)
    if (!(s >= 0 && s <= 1)) bad("lane_time_share", "shares must be in [0, 1]");
  if (r.sandwiched_time && !(*r.sandwiched_time >= 0)) bad("sandwiched_time", "must be >= 0 [s] or null");
  if (!std::isfinite(r.mean_lane) || r.mean_lane < -1) bad("mean_lane", "must be >= -1");
  if (!std::isfinite(r.wall_time) || r.wall_time < 0) bad("wall_time", "must be >= 0 [s]");
  return r;
}

// ----------------------------------------------------------------------------------------------------
// Episodes

namespace {

std::string shell_quote(const std::string& s) { return "'" + replace_all(s, "'", "'\\''") + "'"; }

// One DQN episode by lgl-dqn (`run --row-json`: the episode through the shared agent runner, printed as
// one result row), so the DQN rows have every field the other agents' rows have. Anything else than the
// requested episode's row is a failure of lgl-dqn (std::runtime_error), not bad user input.
EpisodeRow run_dqn_episode(const fs::path& binary, const std::string& model, const EpisodeSpec& spec) {
  const std::string cmd = fmt::format("{} run --agent dqn --model {} --env paper --density {} --duration {} --seed {} --episodes 1 --row-json",
                                      shell_quote(binary.string()), shell_quote(model), spec.density, spec.duration, spec.seed);
  const auto start = std::chrono::steady_clock::now();
  const auto [out, status] = lgl::run_command(cmd);
  if (status != 0) throw std::runtime_error(fmt::format("{}: failed (exit status {})", cmd, status));
  EpisodeRow row;
  try {
    row = row_from_json(parse_json(out, "its output"), "its output");
  } catch (const std::exception& e) {  // not JSON, or a malformed row
    throw std::runtime_error(fmt::format("{}: not one result row: {}", cmd, e.what()));
  }
  // A crash ends the episode early; otherwise it lasts the requested duration (to within one frame).
  const double frame = 1.0 / agents::paper_sim_config(spec.density, spec.seed).simulation_frequency;  // [s]
  const bool full_length = row.crashed || std::abs(row.sim_time - spec.duration) < frame;
  if (row.agent != spec.agent || row.density != spec.density || row.seed != spec.seed || !full_length)
    throw std::runtime_error(fmt::format("{}: its row is for agent {}, density {}, seed {}, {} s", cmd, row.agent,
                                         row.density, row.seed, row.sim_time));
  row.preference = spec.preference;
  row.wall_time = ms_since(start) / 1000.0;
  return row;
}

}  // namespace

EpisodeFn make_episode_fn(const ExperimentConfig& config) {
  validate(config);
  // Parse every preference file now: a bad file fails before any episode runs.
  auto prefs = std::make_shared<std::map<std::string, std::vector<htsl::Preference>>>();
  if (config.study == Study::kPreferences) {
    for (const std::string& name : config.preferences) {
      if (name == "none") continue;
      const fs::path path = fs::path(config.preferences_dir) / (name + ".pref");
      auto& set = (*prefs)[name] = htsl::parse_preferences(read_text(path, "preferences"), path.string());
      if (set.empty()) throw InputError(fmt::format("{}: no preference entries ('<integer> : formula')", path.string()));
      try {
        reasoning::validate_preferences(set);
      } catch (const InputError& e) {
        throw InputError(fmt::format("{}: {}", path.string(), e.what()));
      }
      // In an episode the other cars are named per cycle by the perception: a preference can name only
      // the ego; one naming another car would fail every reasoning call (each cycle a fallback).
      for (const htsl::Preference& p : set)
        for (const std::string& car : htsl::car_constants(*p.formula))
          if (car != htsl::kEgo)
            throw InputError(fmt::format("{}: names car '{}'; in an episode a preference can name only `ego` (use a "
                                         "car variable, e.g. `exists c: ...`)", p.source, car));
    }
  }
  const bool want_dqn = std::find(config.agents.begin(), config.agents.end(), "dqn") != config.agents.end();
  const fs::path dqn_binary = dqn_binary_of(config);
  if (want_dqn) {
    if (::access(dqn_binary.c_str(), X_OK) != 0) {
      const std::string given = config.dqn_binary.empty() || config.dqn_binary == dqn_binary.string()
                                    ? ""
                                    : fmt::format("dqn_binary '{}' is a path, relative to the working directory; PATH "
                                                  "is not searched; ", config.dqn_binary);
      throw InputError(fmt::format("agents: dqn needs the lgl-dqn program, not found at '{}' ({}build with "
                                   "-DLGL_WITH_TORCH=ON or set dqn_binary)", dqn_binary.string(), given));
    }
    for (double d : config.densities)
      if (!fs::exists(dqn_model_for(config, d)))
        throw InputError(fmt::format("dqn_model: no model file '{}' for density {}", dqn_model_for(config, d), d));
    // An lgl-dqn from before --row-json would fail every DQN episode: say so before anything runs.
    const auto [help, status] = lgl::run_command(shell_quote(dqn_binary.string()) + " run --help 2>/dev/null");
    if (status != 0 || help.find("--row-json") == std::string::npos)
      throw InputError(fmt::format("dqn_binary: '{}' has no 'run --row-json' (an older lgl-dqn? rebuild it)", dqn_binary.string()));
    // Each model loads: a corrupt file is bad input now, not a failure in the first DQN episode.
    for (double d : config.densities) {
      const std::string model = dqn_model_for(config, d);
      const auto [out, st] = lgl::run_command(fmt::format(
          "{} run --agent dqn --model {} --env paper --density {} --duration 0.2 --episodes 1 --quiet 2>&1",
          shell_quote(dqn_binary.string()), shell_quote(model), d));
      if (st != 0) {
        std::string why = out.substr(0, out.find('\n'));
        throw InputError(fmt::format("dqn_model: '{}' does not load for density {}: {}", model, d, why));
      }
    }
  }
  agents::AgentOptions options;
  options.time_budget = config.time_budget;
  options.horizon = config.horizon;
  options.w3 = config.w3;
  return [config, prefs, options, dqn_binary](const EpisodeSpec& spec) -> EpisodeRow {
    if (spec.agent == "dqn") return run_dqn_episode(dqn_binary, dqn_model_for(config, spec.density), spec);
    agents::AgentOptions agent_options = options;
    if (spec.preference != "none") {
      if (spec.agent != "lgl") throw InputError(fmt::format("preference '{}': only for agent lgl", spec.preference));
      const auto it = prefs->find(spec.preference);
      if (it == prefs->end()) throw InputError(fmt::format("preference '{}': not loaded", spec.preference));
      agent_options.preferences = it->second;
    }
    const std::unique_ptr<agents::Agent> agent = agents::make_agent(spec.agent, agent_options);
    sim::SimConfig sc = agents::paper_sim_config(spec.density, spec.seed);
    sc.duration = spec.duration;
    sim::Simulator simulator(sc);
    const auto start = std::chrono::steady_clock::now();
    const agents::EpisodeResult result = agents::run_episode(simulator, *agent, spec.seed);
    const double wall = ms_since(start) / 1000.0;
    return make_row(result, spec, wall);
  };
}

// ----------------------------------------------------------------------------------------------------
// Results file

namespace {

using RowKey = std::tuple<std::string, std::string, double, std::uint64_t>;
RowKey key_of(const EpisodeRow& r) { return {r.agent, r.preference, r.density, r.seed}; }
RowKey key_of(const EpisodeSpec& s) { return {s.agent, s.preference, s.density, s.seed}; }

}  // namespace

namespace {

// A header is an object of scalars (what changes the rows, see fingerprint) and `preferences`, an object of
// preference texts; InputError "<where>: header: <key>: ..." otherwise.
void check_header_shape(const nlohmann::json& h, const std::string& where) {
  if (!h.is_object()) throw InputError(fmt::format("{}: header: expected an object", where));
  for (const auto& [key, value] : h.items()) {
    if (key == "preferences") {
      if (!value.is_object())
        throw InputError(fmt::format("{}: header: preferences: expected an object of preference texts, got {}", where,
                                     value.type_name()));
      for (const auto& [set, text] : value.items())
        if (!text.is_string())
          throw InputError(fmt::format("{}: header: preferences.{}: expected a string (the file's text), got {}", where,
                                       set, text.type_name()));
    } else if (value.is_structured()) {
      throw InputError(fmt::format("{}: header: {}: expected a number, string, true/false or null, got {}", where, key,
                                   value.type_name()));
    }
  }
}

}  // namespace

namespace {
// A results file is ours and may hold a million rows (~0.7 GB): not an input of read_file's default limit.
constexpr std::size_t kResultsReadLimit = std::numeric_limits<std::size_t>::max();
}  // namespace

ResultsFile read_results(const std::string& path) {
  ResultsFile out;
  std::error_code ec;
  if (!fs::exists(path, ec)) return out;
  const std::string text = read_text(path, "results", kResultsReadLimit);
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) {  // interrupted while writing this row: it does not count
      out.torn_tail = true;
      break;
    }
    ++line_no;
    const std::string line = text.substr(pos, end - pos);
    const std::string where = fmt::format("{}:{}", path, line_no);
    nlohmann::json j = parse_json(line, where);
    if (line_no == 1) {
      if (!j.is_object() || !j.contains("header"))
        throw InputError(fmt::format("{}: not an `lgl experiment` results file (no header line)", where));
      // Its shape before anything copies, compares or prints it: nlohmann does those recursively, and a
      // hostile depth (300000 nested lists) overflowed the stack; a wrong `preferences` failed deep in a merge
      // with a message naming no file.
      check_header_shape(j["header"], where);
      out.header = std::move(j["header"]);
      // Before the rows: a file of another row format fails on its first row otherwise, with a worse message.
      const nlohmann::json& h = out.header;
      const bool known_study = h.is_object() && h.contains("study") &&
                               (h["study"] == to_string(Study::kTable1) || h["study"] == to_string(Study::kPreferences));
      if (!known_study)
        throw InputError(fmt::format("{}: header: not an `lgl experiment` header (no study table1 or preferences)", where));
      if (h.value("row_format", nlohmann::json()) != kRowFormat)
        throw InputError(fmt::format("{}: header: row_format {} is not this lgl's ({}); re-run the experiment", where,
                                     h.value("row_format", nlohmann::json()).dump(), kRowFormat));
      if (!h.contains("duration") || !h["duration"].is_number())
        throw InputError(fmt::format("{}: header: duration: expected a number [s]", where));
    } else {
      out.rows.push_back(row_from_json(j, where));
    }
    pos = end + 1;
    out.valid_bytes = pos;
  }
  if (line_no == 0 && !text.empty())
    throw InputError(fmt::format("{}: not an `lgl experiment` results file (no header line)", path));
  return out;
}

namespace {

// Where two headers disagree: a key and its value in each (JSON), or nullopt if rows under the two belong to
// one experiment. Every key must be equal but the DQN model (unless `with_dqn_model`), the LGL agent's keys
// (horizon, time_budget, w3; unless `with_lgl_keys`) and the preference texts:
// of those, a set that both name must have the same text ("preferences.<set>"), while a set only one names is
// new to the other and extends the experiment.
struct HeaderConflict {
  std::string key, value_a, value_b;
};
std::optional<HeaderConflict> header_conflict(const nlohmann::json& a, const nlohmann::json& b, bool with_dqn_model,
                                              bool with_lgl_keys = true) {
  const nlohmann::json none = nlohmann::json::object();
  auto field = [&none](const nlohmann::json& h, const std::string& key) -> const nlohmann::json& {
    return h.contains(key) ? h.at(key) : none;
  };
  auto missing_or = [](const nlohmann::json& h, const std::string& key) {
    return h.contains(key) ? h.at(key).dump() : std::string("missing");
  };
  for (const nlohmann::json* h : {&a, &b})
    for (const auto& [key, value] : h->items()) {
      if (key == "dqn_model" && !with_dqn_model) continue;
      if ((key == "horizon" || key == "time_budget" || key == "w3") && !with_lgl_keys) continue;
      if (key == kVersionKey) continue;  // which lgl wrote a file (absent in older ones) changes no row's meaning

      if (key == "preferences" && field(a, key).is_object() && field(b, key).is_object()) {
        for (const auto& [set, text] : value.items())
          if (field(a, key).contains(set) && field(b, key).contains(set) && a.at(key).at(set) != b.at(key).at(set))
            return HeaderConflict{"preferences." + set, a.at(key).at(set).dump(), b.at(key).at(set).dump()};
        continue;
      }
      if (!a.contains(key) || !b.contains(key) || a.at(key) != b.at(key))
        return HeaderConflict{key, missing_or(a, key), missing_or(b, key)};
    }
  return std::nullopt;
}

// `header` with the preference sets of `added` that it lacks (their texts joined in).
nlohmann::json with_preference_sets(nlohmann::json header, const nlohmann::json& added) {
  if (!added.contains("preferences")) return header;
  for (const auto& [set, text] : added.at("preferences").items())
    if (!header["preferences"].contains(set)) header["preferences"][set] = text;
  return header;
}

// An exclusive flock for one run, taken before its results file is read, so that a refused second run changes
// nothing (it used to cut a torn tail and write a header before checking). It is held on a lock file beside
// the results, `results.jsonl.lock`, never renamed or removed: a lock on the directory itself would not reach
// an NFS server, and one on results.jsonl would be lost when a new header is renamed into place.
class ResultsLock {
 public:
  explicit ResultsLock(const fs::path& results) {
    const fs::path path = results.string() + ".lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw InputError(fmt::format("{}: cannot open: {}", path.string(), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      if (err == EWOULDBLOCK)
        throw InputError(fmt::format("{}: another lgl experiment is writing it; use another --out", results.string()));
      throw InputError(fmt::format("{}: cannot lock: {}", path.string(), std::strerror(err)));
    }
  }
  ~ResultsLock() { ::close(fd_); }
  ResultsLock(const ResultsLock&) = delete;
  ResultsLock& operator=(const ResultsLock&) = delete;

 private:
  int fd_ = -1;
};

// "<path>: cannot <what>: <reason>": the user's file or its permissions (exit 2), or the machine's failure
// (a full disk, an I/O error: exit 1, not bad input).
[[noreturn]] void throw_cannot(const fs::path& path, const char* what, int err) {
  const std::string message = fmt::format("{}: cannot {}: {}", path.string(), what, std::strerror(err));
  switch (err) {
    case EACCES: case EPERM: case EROFS: case ETXTBSY: case EISDIR: case ENOENT: case ENOTDIR: case ELOOP: case ENXIO:
      throw InputError(message);
    default:
      throw IoError(message);
  }
}

// The results files of `dir`: its *.jsonl that are regular files (a link to one too), sorted. A dangling link
// or a folder named *.jsonl is skipped; an entry whose kind cannot be read (a symbolic link loop) is an
// InputError naming it: it was a filesystem_error, an "internal error".
std::vector<fs::path> results_files(const fs::path& dir) {
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw InputError(fmt::format("{}: cannot read: {}", dir.string(), ec.message()));
  std::vector<fs::path> files;
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) throw InputError(fmt::format("{}: cannot read: {}", dir.string(), ec.message()));
    if (it->path().extension() != ".jsonl") continue;
    std::error_code kind_ec;
    const bool regular = it->is_regular_file(kind_ec);
    if (kind_ec && kind_ec != std::errc::no_such_file_or_directory && kind_ec != std::errc::not_a_directory)
      throw InputError(fmt::format("{}: cannot read: {}", it->path().string(), kind_ec.message()));
    if (regular) files.push_back(it->path());
  }
  if (ec) throw InputError(fmt::format("{}: cannot read: {}", dir.string(), ec.message()));
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

RunReport run_experiment(const ExperimentConfig& config, const EpisodeFn& episode, const ProgressFn& progress,
                         const StopFn& stop_requested) {
  validate(config);
  const fs::path dir(config.out_dir);
  const fs::path path = dir / "results.jsonl";
  const nlohmann::json fp = fingerprint(config);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("out_dir: cannot create '{}': {}", dir.string(), ec.message()));
  const ResultsLock lock(path);
  ResultsFile existing = read_results(path.string());
  if (!existing.header.is_null()) {
    if (!existing.header.is_object())
      throw InputError(fmt::format("{}: malformed header", path.string()));
    // The DQN model only matters where DQN rows are, in the file or to come; the LGL agent's keys likewise
    // where LGL rows are (they change no Lattice, IDM+MOBIL or DQN row).
    const auto rows_of = [&](const char* agent) {
      return std::find(config.agents.begin(), config.agents.end(), agent) != config.agents.end() ||
             std::any_of(existing.rows.begin(), existing.rows.end(), [&](const EpisodeRow& r) { return r.agent == agent; });
    };
    if (const auto c = header_conflict(existing.header, fp, rows_of("dqn"), rows_of("lgl")))
      throw InputError(fmt::format("{}: written by another config ({} = {} there, {} now); use another --out",
                                   path.string(), c->key, c->value_a, c->value_b));
  }
  // Every check that can refuse the run comes before the file's first change, so that a refused run changes
  // nothing: a read-only file used to get its new header (a rename, which the folder allows) before the open for
  // appending failed, and its torn tail cut by fs::resize_file, whose failure was an "internal error".
  check_output_path((dir / "summary.json").string());  // written at the end: fail now, not after the episodes
  (void)results_files(dir);  // and summarised from these: a file that cannot be read fails now too
  const auto open_for_appending = [&path] {
    const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0) throw_cannot(path, "append", errno);
    return fd;
  };
  FileDescriptor out;  // results.jsonl opened for appending
  if (fs::exists(path, ec)) out.reset(open_for_appending());
  if (existing.header.is_null()) {
    nlohmann::json header = fp;
    header[kVersionKey] = version_text();
    write_file_atomically(path.string(), nlohmann::json{{"header", header}}.dump() + "\n", /*durable=*/true);
    out.reset(open_for_appending());  // the new file
  } else if (const nlohmann::json merged = with_preference_sets(existing.header, fp); merged != existing.header) {
    // New preference sets extend the file: the header gains their texts (the whole file is replaced at once;
    // a torn last row is left out, as below).
    const std::string text = read_file(path.string(), kResultsReadLimit);
    const std::size_t rows_begin = text.find('\n') + 1;
    write_file_atomically(path.string(),  // which keeps the old file's mode (e.g. 0600)
                          nlohmann::json{{"header", merged}}.dump() + "\n" +
                              text.substr(rows_begin, existing.valid_bytes - rows_begin),
                          /*durable=*/true);
    out.reset(open_for_appending());  // the new file, not the replaced one
  } else if (existing.torn_tail) {
    // Drop the row a crash left half-written, through the descriptor checked above.
    if (::ftruncate(out.get(), static_cast<off_t>(existing.valid_bytes)) != 0)
      throw_cannot(path, "cut its torn last line", errno);
  }

  std::set<RowKey> done;
  for (const EpisodeRow& r : existing.rows) done.insert(key_of(r));
  std::vector<EpisodeSpec> todo;
  RunReport report;
  for (const EpisodeSpec& s : plan_episodes(config)) {
    if (done.count(key_of(s))) ++report.skipped;
    else todo.push_back(s);
  }
  if (todo.empty()) return report;

  const int fd = out.get();
  std::mutex mutex;
  std::exception_ptr failure;
  bool write_failed = false;  // guarded by mutex
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  const int total = static_cast<int>(todo.size());
  std::atomic<bool> interrupted{false};
  auto worker = [&] {
    while (!stop.load()) {
      if (stop_requested && stop_requested()) {
        interrupted.store(true);
        return;
      }
      const std::size_t i = next.fetch_add(1);
      if (i >= todo.size()) return;
      try {
        const EpisodeRow row = episode(todo[i]);
        const std::string line = to_json(row).dump() + "\n";
        std::lock_guard<std::mutex> lock(mutex);
        if (write_failed) return;  // the file may end in a partial line: append nothing more
        try {
          // A failed write (a full disk) is the machine's failure, "lgl: error: ...", not an internal one.
          if (const int err = write_all(fd, line); err != 0)  // one write() of the whole line, then fsync
            throw IoError(fmt::format("{}: cannot write: {}", path.string(), std::strerror(err)));
          if (::fsync(fd) != 0)
            throw IoError(fmt::format("{}: cannot sync: {}", path.string(), std::strerror(errno)));
        } catch (...) {  // recorded before the lock is released, so no other worker appends after it
          write_failed = true;
          if (!failure) failure = std::current_exception();
          stop.store(true);
          return;
        }
        ++report.ran;
        if (progress) progress(row, report.ran, total);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (stop_requested && stop_requested()) {
          // After a stop request an episode that fails was most likely stopped by the same signal (Ctrl-C
          // reaches lgl-dqn, which runs the DQN episodes, too): an interruption, not an error.
          interrupted.store(true);
        } else if (!failure) {
          failure = std::current_exception();
        }
        stop.store(true);
        return;
      }
    }
  };
  const int jobs = std::min<int>(config.jobs, total);
  if (jobs <= 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
  }
  out.reset();
  if (failure) std::rethrow_exception(failure);
  report.interrupted = interrupted.load() && report.ran < total;
  return report;
}

// ----------------------------------------------------------------------------------------------------
// Summary

Stat stat_of(const std::vector<double>& values) {
  Stat s;
  double sum = 0.0;
  std::vector<double> finite;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      finite.push_back(v);
    }
  s.n = static_cast<int>(finite.size());
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  if (s.n >= 2) {
    double sq = 0.0;
    for (double v : finite) sq += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(sq / (s.n - 1));
  }
  s.median = agents::percentile(std::move(finite), 0.5);
  return s;
}

namespace {

// Table I's row order: known_agents() is listed in it (rows hold only those, row_from_json checks).
int agent_rank(const std::string& a) {
  const std::vector<std::string>& order = known_agents();
  const auto it = std::find(order.begin(), order.end(), a);
  return static_cast<int>(it - order.begin());
}

// "none" first, then pf1 < pf2 < ... < pf10 (numeric suffix), then other names alphabetically.
bool pref_less(const std::string& a, const std::string& b) {
  auto rank = [](const std::string& p) -> std::pair<int, long> {
    if (p == "none") return {0, 0};
    if (p.size() > 2 && p.size() < 12 && p.rfind("pf", 0) == 0 &&
        std::all_of(p.begin() + 2, p.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      return {1, std::stol(p.substr(2))};
    return {2, 0};
  };
  const auto ra = rank(a), rb = rank(b);
  if (ra != rb) return ra < rb;
  return a < b;
}

const char* method_name(const std::string& agent) {
  if (agent == "lgl") return "LGL+Lattice";
  if (agent == "lattice") return "Lattice";
  if (agent == "dqn") return "RL (DQN)";
  if (agent == "idm-mobil") return "IDM+MOBIL";
  return nullptr;
}

std::string density_label(double d) {
  if (d == 1.0) return "High (1.0)";
  if (d == 0.5) return "Low (0.5)";
  return fmt::format("{:g}", d);
}

std::string cell(const Stat& s, int digits = 2) {
  if (s.n == 0) return "–";
  if (s.n < 2) return fmt::format("{:.{}f} (–)", s.mean, digits);
  return fmt::format("{:.{}f} ({:.{}f})", s.mean, digits, s.sd, digits);
}

nlohmann::json stat_json(const Stat& s) {
  return {{"n", s.n}, {"mean", s.n ? nlohmann::json(s.mean) : nlohmann::json(nullptr)},
          {"sd", s.n >= 2 ? nlohmann::json(s.sd) : nlohmann::json(nullptr)},
          {"median", s.n ? nlohmann::json(s.median) : nlohmann::json(nullptr)}};
}

}  // namespace

std::vector<GroupSummary> summarise(const std::vector<EpisodeRow>& rows) {
  // Sums in seed order, not file order (parallel jobs and resumes append in completion order), so that
  // the same episodes give the same figures bit for bit; stable, so the first of duplicates wins.
  std::vector<const EpisodeRow*> sorted;
  for (const EpisodeRow& r : rows) sorted.push_back(&r);
  std::stable_sort(sorted.begin(), sorted.end(), [](const EpisodeRow* a, const EpisodeRow* b) { return key_of(*a) < key_of(*b); });
  // Sorted by key, a group's rows and a row's duplicates are adjacent.
  std::vector<std::vector<const EpisodeRow*>> groups;
  std::vector<GroupSummary> out;
  const EpisodeRow* prev = nullptr;
  for (const EpisodeRow* rp : sorted) {
    const EpisodeRow& r = *rp;
    if (prev != nullptr && key_of(*prev) == key_of(r)) continue;
    if (prev == nullptr || prev->agent != r.agent || prev->preference != r.preference || prev->density != r.density) {
      GroupSummary s;
      s.agent = r.agent;
      s.preference = r.preference;
      s.density = r.density;
      out.push_back(s);
      groups.emplace_back();
    }
    groups.back().push_back(&r);
    prev = &r;
  }
  for (std::size_t g = 0; g < out.size(); ++g) {
    GroupSummary& s = out[g];
    const auto& rs = groups[g];
    s.episodes = static_cast<int>(rs.size());
    auto collect = [&](auto fn) {
      std::vector<double> v;
      for (const EpisodeRow* r : rs) {
        const std::optional<double> x = fn(*r);
        if (x) v.push_back(*x);
      }
      return stat_of(v);
    };
    using O = std::optional<double>;
    s.speed = collect([](const EpisodeRow& r) { return O(r.mean_speed); });
    s.min_ttc = collect([](const EpisodeRow& r) { return r.min_ttc_front; });
    int successes = 0;
    for (const EpisodeRow* r : rs) {
      successes += r->success ? 1 : 0;
      s.crashes += r->crashed ? 1 : 0;
    }
    s.success_pct = 100.0 * successes / static_cast<double>(rs.size());
    s.overtakes_right = collect([](const EpisodeRow& r) { return O(r.overtakes_right); });
    s.overtakes_left = collect([](const EpisodeRow& r) { return O(r.overtakes_left); });
    s.pull_out_overtakes_right = collect([](const EpisodeRow& r) { return O(r.pull_out_overtakes_right); });
    s.pull_out_overtakes_left = collect([](const EpisodeRow& r) { return O(r.pull_out_overtakes_left); });
    s.lane_changes = collect([](const EpisodeRow& r) { return O(r.lane_changes); });
    s.lane_changes_left = collect([](const EpisodeRow& r) { return r.lane_changes_left < 0 ? O() : O(r.lane_changes_left); });
    s.lane_changes_right = collect([](const EpisodeRow& r) { return r.lane_changes_right < 0 ? O() : O(r.lane_changes_right); });
    s.rightmost_share = collect([](const EpisodeRow& r) { return r.lane_time_share.empty() ? O() : O(r.lane_time_share.back()); });
    s.leftmost_share = collect([](const EpisodeRow& r) { return r.lane_time_share.empty() ? O() : O(r.lane_time_share.front()); });
    s.mean_lane = collect([](const EpisodeRow& r) { return r.mean_lane < 0 ? O() : O(r.mean_lane); });
    s.sandwiched_time = collect([](const EpisodeRow& r) { return r.sandwiched_time; });
    s.rss_violation_frames = collect([](const EpisodeRow& r) { return O(r.rss_violation_frames); });
    s.wall_time = collect([](const EpisodeRow& r) { return O(r.wall_time); });
  }
  std::stable_sort(out.begin(), out.end(), [](const GroupSummary& a, const GroupSummary& b) {
    if (a.density != b.density) return a.density > b.density;
    if (agent_rank(a.agent) != agent_rank(b.agent)) return agent_rank(a.agent) < agent_rank(b.agent);
    if (a.agent != b.agent) return a.agent < b.agent;
    return pref_less(a.preference, b.preference);
  });
  return out;
}

std::string table1_markdown(const std::vector<GroupSummary>& groups) {
  // A preference study without the "none" baseline has no Table I row: no table, not an empty one.
  if (std::none_of(groups.begin(), groups.end(), [](const GroupSummary& g) { return g.preference == "none"; }))
    return "";
  std::string md =
      "| Dens. | Method | Ave. Speed [m/s] | Min. TTC [s] | Succ.% | episodes | finite TTC | median min. TTC [s] | crashes | R0 frames |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const GroupSummary& g : groups) {
    if (g.preference != "none") continue;
    const char* m = method_name(g.agent);
    md += fmt::format("| {} | {} | {} | {} | {:.1f} | {} | {} | {} | {} | {} |\n", density_label(g.density),
                      m ? m : g.agent.c_str(), cell(g.speed), cell(g.min_ttc), g.success_pct, g.episodes, g.min_ttc.n,
                      g.min_ttc.n ? fmt::format("{:.2f}", g.min_ttc.median) : "–", g.crashes,
                      cell(g.rss_violation_frames, 1));
  }
  return md;
}

std::string preferences_markdown(const std::vector<GroupSummary>& groups) {
  const bool any = std::any_of(groups.begin(), groups.end(), [](const GroupSummary& g) { return g.preference != "none"; });
  if (!any) return "";
  std::string md =
      "| Dens. | Pref. | episodes | overtakes right | overtakes left | pull-outs right (Pf1) | pull-outs left (Pf2) | "
      "rightmost lane share | leftmost lane share | mean lane | sandwiched [s] | lane changes (left/right) | "
      "Ave. Speed [m/s] | Succ.% |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const GroupSummary& g : groups) {
    if (g.agent != "lgl") continue;
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1f} / {:.1f} | {} | {:.1f} |\n",
                      density_label(g.density), g.preference, g.episodes, cell(g.overtakes_right), cell(g.overtakes_left),
                      cell(g.pull_out_overtakes_right), cell(g.pull_out_overtakes_left), cell(g.rightmost_share), cell(g.leftmost_share), cell(g.mean_lane), cell(g.sandwiched_time),
                      g.lane_changes_left.mean, g.lane_changes_right.mean, cell(g.speed), g.success_pct);
  }
  return md;
}

nlohmann::json summary_json(const std::vector<GroupSummary>& groups) {
  nlohmann::json arr = nlohmann::json::array();
  for (const GroupSummary& g : groups) {
    arr.push_back({{"agent", g.agent},
                   {"preference", g.preference},
                   {"density", g.density},
                   {"episodes", g.episodes},
                   {"ave_speed", stat_json(g.speed)},
                   {"min_ttc_front", stat_json(g.min_ttc)},
                   {"success_pct", g.success_pct},
                   {"crashes", g.crashes},
                   {"overtakes_right", stat_json(g.overtakes_right)},
                   {"overtakes_left", stat_json(g.overtakes_left)},
                   {"pull_out_overtakes_right", stat_json(g.pull_out_overtakes_right)},
                   {"pull_out_overtakes_left", stat_json(g.pull_out_overtakes_left)},
                   {"lane_changes", stat_json(g.lane_changes)},
                   {"lane_changes_left", stat_json(g.lane_changes_left)},
                   {"lane_changes_right", stat_json(g.lane_changes_right)},
                   {"rightmost_lane_share", stat_json(g.rightmost_share)},
                   {"leftmost_lane_share", stat_json(g.leftmost_share)},
                   {"mean_lane", stat_json(g.mean_lane)},
                   {"sandwiched_time", stat_json(g.sandwiched_time)},
                   {"rss_violation_frames", stat_json(g.rss_violation_frames)},
                   {"wall_time", stat_json(g.wall_time)}});
  }
  return {{"groups", arr}};
}

std::string summarise_dir(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(fmt::format("{}: not a directory", dir));
  const std::vector<fs::path> files = results_files(dir);
  if (files.empty()) throw InputError(fmt::format("{}: no *.jsonl results file", dir));
  std::vector<EpisodeRow> rows;
  nlohmann::json merged_header;  // the first file's header with every file's preference sets
  std::string first_file;
  std::map<std::string, std::string> set_source;  // "preferences.<set>" -> the first file that holds it
  // A repeated episode must be the same in every file (else which file is read first would decide the table).
  std::map<RowKey, std::pair<nlohmann::json, std::string>> seen;
  for (const fs::path& f : files) {
    ResultsFile r = read_results(f.string());
    if (merged_header.is_null()) {
      merged_header = r.header;
      first_file = f.string();
    }
    // Files of one table must describe the same experiment (e.g. a DQN file of another episode length): every
    // header key that changes the rows, but the DQN model (a DQN file is made apart from the others).
    // Against the preference sets of every file read so far, not only the first one's (a set the first file
    // lacks must still have one text across the others).
    if (const auto c = header_conflict(r.header, merged_header, /*with_dqn_model=*/false))
      throw InputError(fmt::format("{}: {} = {}, but {} has {}", f.string(), c->key, c->value_a,
                                   c->key.starts_with("preferences.") ? set_source.at(c->key) : first_file, c->value_b));
    if (r.header.contains("preferences") && r.header.at("preferences").is_object())
      for (const auto& [set, text] : r.header.at("preferences").items())
        set_source.emplace("preferences." + set, f.string());
    merged_header = with_preference_sets(merged_header, r.header);
    for (const EpisodeRow& row : r.rows) {
      nlohmann::json j = to_json(row);
      j.erase("wall_time");
      const auto [it, fresh] = seen.emplace(key_of(row), std::make_pair(j, f.string()));
      if (!fresh && it->second.first != j)
        throw InputError(fmt::format("{}: episode {} {} density {} seed {} differs from the one in {}", f.string(), row.agent,
                                     row.preference, row.density, row.seed, it->second.second));
    }
    rows.insert(rows.end(), r.rows.begin(), r.rows.end());
  }
  if (rows.empty()) throw InputError(fmt::format("{}: the results files hold no episode yet", dir));
  const std::vector<GroupSummary> groups = summarise(rows);
  write_file_atomically((fs::path(dir) / "summary.json").string(), summary_json(groups).dump(2) + "\n", /*durable=*/true);
  std::string md = table1_markdown(groups);
  const std::string pref = preferences_markdown(groups);
  if (!pref.empty()) md += (md.empty() ? "" : "\n") + pref;
  return md;
}

}  // namespace lgl::experiment
