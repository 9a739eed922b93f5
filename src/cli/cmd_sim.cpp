// lgl sim: run one highway episode (random or from an exact state), write a per-frame trace, print
// the episode metrics; or (--calibrate) print traffic statistics beside the NDE targets.
#include <cmath>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <limits>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "interrupt.hpp"
#include "lgl/sim/calibration.hpp"
#include "lgl/sim/config.hpp"
#include "lgl/sim/controllers.hpp"
#include "lgl/sim/simulator.hpp"
#include "lgl/util/decimal.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"

namespace lgl::cli {

namespace {

struct SimOptions {
  std::string config;
  std::string init;
  std::string trace;
  std::string controller = "idle";
  std::string ego_action;
  std::uint64_t seed = 0;
  bool seed_given = false;
  int steps = -1;
  bool float32_action = false;
  bool calibrate = false;
  int episodes = 20;
};


// Writes trace rows through a temporary beside the file, in chunks, and moves it into place at the end
// (lgl::AtomicFile): a long trace of many cars is not held in memory (it took twice its size), and a failed
// run leaves nothing. The program's own standard output is written at the end, as a whole.
class TraceWriter {
 public:
  explicit TraceWriter(std::string path) : path_(std::move(path)) {
    if (path_.empty()) return;
    if (standard_stream_fd(path_) < 0) {
      try {
        file_.emplace(path_);
      } catch (const InputError& e) {
        throw InputError(std::string("--trace: ") + e.what());
      }
    }
    out_ = "frame,id,x,y,heading,speed,lane,crashed\n";
  }
  void add(const sim::Observation& o) {
    if (path_.empty()) return;
    row(o.frame, o.ego);
    for (const auto& u : o.others) row(o.frame, u);
    if (file_ && out_.size() >= kChunk) flush();
  }
  void commit() {
    if (path_.empty()) return;
    try {
      if (!file_) {
        write_file_atomically(path_, out_);
        return;
      }
      flush();
      file_->commit();
    } catch (const InputError& e) {
      throw InputError(std::string("--trace: ") + e.what());
    }
  }

 private:
  static constexpr std::size_t kChunk = 1 << 20;  // [bytes]
  void flush() {
    file_->append(out_);
    out_.clear();
  }
  void row(int frame, const sim::VehicleState& u) {
    fmt::format_to(std::back_inserter(out_), "{},{},{},{},{},{},{},{}\n", frame, u.id, round_trip_text(u.x),
                   round_trip_text(u.y), round_trip_text(u.heading), round_trip_text(u.speed), u.lane, u.crashed ? 1 : 0);
  }
  std::string path_;
  std::optional<AtomicFile> file_;
  std::string out_;
};

nlohmann::json json_num(double d) { return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(nullptr); }

nlohmann::json metrics_json(const sim::Simulator& s) {
  const sim::EpisodeMetrics& m = s.metrics();
  nlohmann::json j;
  j["frames"] = m.frames;
  j["time"] = m.time;
  j["mean_speed"] = m.mean_speed;
  j["distance"] = m.distance;
  j["min_ttc_front"] = json_num(m.min_ttc_front);  // null = never closing on a leader
  j["min_ttc_rear"] = json_num(m.min_ttc_rear);
  j["crashed"] = m.crashed;
  j["success"] = m.success;
  j["rss_violation_frames"] = m.rss_violation_frames;
  j["lane_changes"] = m.lane_changes;
  j["lane_changes_left"] = m.lane_changes_left;
  j["lane_changes_right"] = m.lane_changes_right;
  j["overtakes_left"] = m.overtakes_left;
  j["overtakes_right"] = m.overtakes_right;
  j["pull_out_overtakes_left"] = m.pull_out_overtakes_left;
  j["pull_out_overtakes_right"] = m.pull_out_overtakes_right;
  j["lane_time_share"] = m.lane_time_share;
  j["sandwiched_time"] = m.sandwiched_time;
  return j;
}

sim::EgoCommand parse_ego_action(const std::string& s) {
  const auto comma = s.find(',');
  if (comma == std::string::npos) throw InputError("--ego-action: expected ACC,STEER, got \"" + s + "\"");
  // decimal as every number on the command line (stod alone also reads " 1", "0x1p-1" and "inf")
  const std::optional<double> acc = parse_decimal_number(s.substr(0, comma));
  const std::optional<double> steer = parse_decimal_number(s.substr(comma + 1));
  if (!acc || !steer) throw InputError("--ego-action: expected two decimal numbers ACC,STEER, got \"" + s + "\"");
  return sim::EgoCommand::continuous(*acc, *steer);
}

void run_calibration(const SimOptions& o) {
  sim::SimConfig cfg = o.config.empty() ? sim::SimConfig{} : sim::load_sim_config(o.config);
  if (o.config.empty()) {
    cfg.traffic = sim::TrafficModel::Nde;
    cfg.duration = 60.0;
  }
  // Every episode's headways are kept for the quantiles (~0.4 MB per 60 s episode of 50 cars): 1000 is far
  // beyond the 30 of docs/sim.md and stays well below a gigabyte; 2^31-1 was accepted.
  constexpr int kMaxCalibrationEpisodes = 1000;
  if (o.episodes < 1 || o.episodes > kMaxCalibrationEpisodes)
    throw InputError(fmt::format("--episodes: must be in 1..{}, got {}", kMaxCalibrationEpisodes, o.episodes));
  const sim::TrafficStats st = sim::measure_traffic(cfg, o.episodes, o.seed_given ? o.seed : cfg.seed);
  const sim::TrafficTargets t;
  std::cout << fmt::format("traffic model {}, {} episodes x {} s, {} vehicles, density {}\n",
                           sim::to_string(cfg.traffic), st.episodes, cfg.duration, cfg.vehicles_count, cfg.density);
  std::cout << fmt::format("{:<28}{:>12}{:>16}\n", "statistic", "measured", "NDE target");
  std::cout << fmt::format("{:<28}{:>12.2f}{:>16.2f}\n", "speed mean [m/s]", st.speed_mean, t.speed_mean);
  std::cout << fmt::format("{:<28}{:>12.2f}{:>16.2f}\n", "speed sd [m/s]", st.speed_sd, t.speed_sd);
  std::cout << fmt::format("{:<28}{:>12.2f}{:>16.2f}\n", "time headway p25 [s]", st.headway_p25, t.headway_p25);
  std::cout << fmt::format("{:<28}{:>12.2f}{:>16.2f}\n", "time headway p50 [s]", st.headway_p50, t.headway_p50);
  std::cout << fmt::format("{:<28}{:>12.2f}{:>16.2f}\n", "time headway p75 [s]", st.headway_p75, t.headway_p75);
  std::cout << fmt::format("{:<28}{:>12.3f}{:>16}\n", "lane changes per veh-km", st.lc_per_veh_km,
                           fmt::format("{:.3f}-{:.3f}", t.lc_per_veh_km_lo, t.lc_per_veh_km_hi));
  std::cout << fmt::format("samples: {} speed, {} headway, {:.0f} veh-km, {} lane changes; ego crashes {}, "
                           "traffic crashed share {:.4f}\n",
                           st.speed_samples, st.headway_samples, st.vehicle_km, st.lane_changes, st.ego_crashes,
                           st.traffic_crash_share);
}

void run_sim(const SimOptions& o) {
  if (!o.trace.empty()) check_output_path(o.trace);  // now, not after the whole simulation
  if (o.calibrate) {
    run_calibration(o);
    return;
  }
  sim::SimConfig cfg = o.config.empty() ? sim::SimConfig{} : sim::load_sim_config(o.config);
  std::unique_ptr<sim::Simulator> s;
  sim::EgoCommand fixed;
  bool has_fixed = false;
  if (!o.ego_action.empty()) {
    fixed = parse_ego_action(o.ego_action);
    has_fixed = true;
  }
  if (o.float32_action) {  // HighwayEnv ContinuousAction defaults: +-5 m/s^2, +-pi/4
    cfg.float32_action = true;
    cfg.max_acceleration = 5.0;
    cfg.max_steering = 0.7853981633974483;
  }
  if (!o.init.empty()) {
    const sim::InitialState st = sim::load_initial_state(o.init);
    if (!o.config.empty()) {
      // The state file gives every vehicle (all IDM but the ego) and the run has no time limit: keys for
      // spawning, NDE traffic or the episode's length would be silently ignored. Compared with the defaults,
      // as the loaded config does not say which keys the file had (a key set to its default changes nothing).
      const sim::SimConfig d;
      const std::pair<const char*, bool> unused[] = {
          {"traffic", cfg.traffic != d.traffic},
          {"vehicles_count", cfg.vehicles_count != d.vehicles_count},
          {"density", cfg.density != d.density},
          {"duration", cfg.duration != d.duration},
          {"policy_frequency", cfg.policy_frequency != d.policy_frequency},
          {"seed", cfg.seed != d.seed},
          {"ego_initial_speed", cfg.ego_initial_speed != d.ego_initial_speed},
          {"ego_initial_lane", cfg.ego_initial_lane != d.ego_initial_lane},
          {"ego_spacing", cfg.ego_spacing != d.ego_spacing},
          {"lanes", cfg.lanes != d.lanes},
          {"nde", !(cfg.nde == d.nde)},
          // the state's own rate wins, if it has one
          {"simulation_frequency", st.simulation_frequency && cfg.simulation_frequency != d.simulation_frequency},
      };
      for (const auto& [key, set] : unused)
        if (set)
          throw InputError(fmt::format("{}: {}: not used with --init (the state file gives the vehicles, lanes and "
                                       "frames; every other car is IDM)",
                                       o.config, key));
    }
    if (st.simulation_frequency) cfg.simulation_frequency = *st.simulation_frequency;
    if (!has_fixed && st.ego_action) {
      fixed = *st.ego_action;
      has_fixed = true;
    }
    if (o.steps < 0) throw InputError("--steps: required with --init (number of frames)");
    cfg.policy_frequency = cfg.simulation_frequency;
    if (o.steps > sim::kMaxFrames) throw InputError(fmt::format("--steps: at most {}", sim::kMaxFrames));
    // no time limit: --steps frames or the ego's crash (one frame short of the cap, against rounding)
    cfg.duration = (sim::kMaxFrames - 1) / cfg.simulation_frequency;
    s = std::make_unique<sim::Simulator>(cfg);
    s->reset(st);
  } else {
    s = std::make_unique<sim::Simulator>(cfg);
    s->reset(o.seed_given ? o.seed : cfg.seed);
  }
  // Ctrl-C: stop between frames with nothing written (the trace's temporary is removed), instead of dying
  // with a partial temporary of a streamed trace beside the file.
  const InterruptScope interrupt;
  TraceWriter trace(o.trace);
  sim::Observation obs;
  s->observe(obs);
  trace.add(obs);
  const sim::EgoCommand idle = sim::EgoCommand::meta_action(sim::MetaAction::Idle);
  int frames = 0;
  while (!s->done() && (o.steps < 0 || frames < o.steps)) {
    if (InterruptScope::requested())
      throw Interrupted(fmt::format("interrupted at frame {}; nothing written", frames));
    const bool decide = frames % s->frames_per_step() == 0;
    if (decide) {
      sim::EgoCommand c = has_fixed ? fixed : (o.controller == "idm" ? sim::idm_lane_keeping_command(obs) : idle);
      s->step_frame(&c);
    } else {
      s->step_frame(nullptr);
    }
    ++frames;
    s->observe(obs);
    trace.add(obs);
  }
  trace.commit();
  std::cout << metrics_json(*s).dump() << "\n";
}

}  // namespace

void add_sim_commands(CLI::App& app) {
  auto opts = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand("sim", "Run a highway episode and write a per-frame trace");
  cmd->add_option("--config", opts->config,
                  "SimConfig YAML file, keys as in config/sim.yaml; without it the built-in defaults (IDM traffic, "
                  "40 s; for --calibrate NDE traffic, 60 s)");
  CLI::Option* seed = cmd->add_option("--seed", opts->seed, "episode seed (default: the config's)")
                          ->check(non_negative_int64())
                          ->each([opts](const std::string&) { opts->seed_given = true; });
  CLI::Option* trace = cmd->add_option("--trace", opts->trace, "write frame,id,x,y,heading,speed,lane,crashed CSV here")
                           ->check(non_empty_path());
  CLI::Option* controller =
      cmd->add_option("--controller", opts->controller, "ego controller: idle (meta IDLE) | idm")
          ->check(CLI::IsMember({"idle", "idm"}))
          ->capture_default_str();
  CLI::Option* init = cmd->add_option("--init", opts->init, "start from an exact state JSON (golden-trace format)");
  CLI::Option* steps = cmd->add_option("--steps", opts->steps, "number of simulation frames to run (required with --init; default: until the episode ends)")
                           ->check(CLI::Range(0, std::numeric_limits<int>::max()));
  CLI::Option* action =
      cmd->add_option("--ego-action", opts->ego_action, "hold this continuous ego command ACC,STEER [m/s^2, rad]");
  CLI::Option* f32 = cmd->add_flag("--float32-action", opts->float32_action,
                                   "quantise the ego command like HighwayEnv's float32 ContinuousAction (+-5 m/s^2, +-pi/4)");
  CLI::Option* calibrate = cmd->add_flag("--calibrate", opts->calibrate, "print traffic statistics beside the NDE targets");
  CLI::Option* episodes =
      cmd->add_option("--episodes", opts->episodes, "episodes for --calibrate (1..1000)")->capture_default_str();
  // Options a mode does not use are errors, not silently ignored.
  for (CLI::Option* o : {trace, controller, init, steps, action, f32}) calibrate->excludes(o);
  init->excludes(seed);  // (--controller drives the ego when neither the file nor --ego-action gives a command)
  episodes->needs(calibrate);
  cmd->callback([opts]() { run_sim(*opts); });
}

}  // namespace lgl::cli
