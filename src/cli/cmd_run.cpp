// lgl demo / lgl run: one 60 s highway episode with an agent (LGL+Lattice, Lattice, IDM+MOBIL).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cmd_dqn.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "lgl/agents/episode.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/sim/simulator.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"
#include "lgl/viz/render.hpp"
#include "lgl/viz/scene.hpp"
#include "lgl/viz/video.hpp"

namespace lgl::cli {
namespace {

struct RunOptions {
  std::string agent = "lgl";
  double density = 1.0;
  std::uint64_t seed = 0;
  std::string out;  // empty: no files
  double time_budget = 0.0;  // LGL reasoning budget per call [s]; <= 0: none (deterministic)
  int horizon = agents::kLglHorizon;
  std::string lane_scope = "all";
  bool no_commit = false;  // LGL: re-reason on every snapshot change, even mid-lane-change
  bool no_hold = false;    // LGL: IDM fallback only (no tracking of the last trajectory)
  bool rescue = false;     // LGL: rescue with a lane change (LglAgentParams::rescue_with_successors)
  double w3 = 0.0;         // LGL: consistency weight
  std::string model;       // dqn: model file (forwarded to lgl-dqn)
  int episodes = 1;        // dqn: episodes (forwarded to lgl-dqn)
  bool no_timing = false;  // trace.csv without the wall-clock cycle_ms column (comparable byte for byte)
};

// The scene of one step: lanes, cars, ego, the planned trajectory and the guidance area (the
// s-interval at the trajectory's end speed for t = 1..4 s, drawn on the target lane).
viz::Scene make_scene(const sim::Observation& obs, const agents::Agent& agent) {
  viz::Scene scene;
  scene.lanes_count = obs.road.lanes;
  scene.lane_width = obs.road.lane_width;
  auto car = [](const sim::VehicleState& v, bool ego) {
    viz::CarShape c;
    c.x = v.x;
    c.y = v.y;
    c.heading = v.heading;
    c.length = v.length;
    c.width = v.width;
    c.ego = ego;
    c.color = v.crashed ? viz::colors::kCrashed : ego ? viz::colors::kEgo : viz::colors::kCar;
    return c;
  };
  for (const sim::VehicleState& v : obs.others) scene.cars.push_back(car(v, false));
  scene.cars.push_back(car(obs.ego, true));
  const agents::StepInfo& step = agent.last_step();
  if (step.trajectory)
    for (const auto& p : step.trajectory->points) scene.trajectory.push_back({p.x, p.y});
  if (step.area) {
    const guidance::GuidanceArea& area = *step.area;
    const double v = step.trajectory ? step.trajectory->end.v : 0.5 * (area.params().v_min + area.params().v_max);
    const double y = area.l_center();
    const double half = 0.5 * obs.road.lane_width - 0.3;
    for (double tau = area.params().t_min; tau <= area.params().t_max + 1e-9; tau += 1.0) {
      const guidance::SInterval iv = area.interval(tau, std::clamp(v, area.params().v_min, area.params().v_max));
      if (iv.empty()) continue;
      viz::AreaOverlay o;
      o.polygon = {{iv.lo, y - half}, {iv.hi, y - half}, {iv.hi, y + half}, {iv.lo, y + half}};
      o.label = fmt::format("t={:g}", tau);
      scene.areas.push_back(std::move(o));
    }
  }
  scene.text = fmt::format("{}  t={:.1f} s  v={:.1f} m/s  lane {}{}", agent.name(), obs.time, obs.ego.speed,
                           obs.ego.lane, step.fallback ? fmt::format("  FALLBACK ({})", agents::to_string(step.reason)) : "");
  return scene;
}

void run(const RunOptions& opt) {
  {
    reasoning::ReasoningParams rp;
    rp.horizon = opt.horizon;
    rp.time_budget = opt.time_budget;
    rp.w3 = opt.w3;
    validate_reasoning_options(rp);
  }
  agents::AgentOptions agent_options;
  agent_options.time_budget = opt.time_budget;
  agent_options.horizon = opt.horizon;
  agent_options.commit_lane_change = !opt.no_commit;
  agent_options.hold_last_trajectory = !opt.no_hold;
  agent_options.rescue_with_successors = opt.rescue;
  agent_options.w3 = opt.w3;
  if (opt.lane_scope == "all") agent_options.lane_scope = guidance::LaneScope::kAllLanes;
  else if (opt.lane_scope == "nearby") agent_options.lane_scope = guidance::LaneScope::kNearbyLanes;
  else throw InputError(fmt::format("--lane-scope: expected 'all' or 'nearby', got '{}'", opt.lane_scope));
  auto agent = agents::make_agent(opt.agent, agent_options);
  const sim::SimConfig config = agents::paper_sim_config(opt.density, opt.seed);
  namespace fs = std::filesystem;
  const int png_every = static_cast<int>(std::lround(10.0 * config.policy_frequency));
  const auto png_path = [&](int step) { return (fs::path(opt.out) / fmt::format("frame_{:04d}.png", step)).string(); };
  const std::string trace_path = (fs::path(opt.out) / "trace.csv").string();
  const std::string gif_path = (fs::path(opt.out) / "demo.gif").string();
  // Ctrl-C: stop between steps; nothing is written (the GIF's temporary goes). Installed before any folder is
  // created, so that an early signal cannot leave them (the default action would end the process at once).
  const InterruptScope interrupt;
  // Folders this run creates are removed again if it fails or is interrupted (only those, and only if empty).
  std::optional<CreatedDirectories> folders;
  if (!opt.out.empty()) {
    try {
      folders.emplace(opt.out);
    } catch (const InputError& e) {
      throw InputError(fmt::format("--out: {}", e.what()));
    }
    // Every file the run can write, now and not after the episode: the frames' steps are known in advance.
    check_output_path(trace_path);
    check_output_path(gif_path);
    // (one more than duration * f_pol: HighwayEnv's float sum of policy periods may need a last step, docs/sim.md)
    const int steps = static_cast<int>(std::ceil(config.duration * config.policy_frequency)) + 1;
    for (int i = png_every; i < steps; i += png_every) check_output_path(png_path(i));
  }
  sim::Simulator simulator(config);
  // Drawings: a GIF at 5 fps (every 3rd step of 15 Hz) and PNG frames every 10 s.
  std::unique_ptr<viz::VideoWriter> gif;
  // PNG frames are kept (encoded) until the episode ends and written with the trace: an interrupted run used to
  // leave its first frames among those of an earlier run in the same folder.
  std::vector<std::pair<std::string, std::string>> pngs;
  const viz::Camera camera;
  if (!opt.out.empty()) {
    if (viz::ffmpeg_available())
      gif = std::make_unique<viz::VideoWriter>(gif_path, camera.width, camera.height, 5.0, viz::VideoFormat::kGif);
    else
      std::cerr << "lgl: warning: ffmpeg not found, no GIF written\n";
  }
  int step_index = 0;
  const agents::StepHook hook = [&](const sim::Simulator&, const sim::Observation& obs, const agents::Agent& a) {
    if (InterruptScope::requested())
      throw Interrupted(fmt::format("interrupted at t = {:.2f} s; nothing written", obs.time));
    if (opt.out.empty()) return;
    const int i = step_index++;
    const bool png = i > 0 && i % png_every == 0;
    if (!(gif && i % 3 == 0) && !png) return;
    const viz::Image image = viz::render(make_scene(obs, a), camera);
    if (gif && i % 3 == 0) gif->add(image);
    if (png) pngs.emplace_back(png_path(i), viz::encode_png(image, png_path(i)));
  };
  const auto stop_if_interrupted = [] {
    if (InterruptScope::requested()) throw Interrupted("interrupted; nothing written");
  };
  // A failure while a signal is pending came most likely from that signal (e.g. a SIGTERM or SIGINT sent to
  // ffmpeg's process group too, which then stops taking frames or finishing the GIF): the interruption, not an
  // error. A terminal's Ctrl-C reaches lgl only (ffmpeg has a process group of its own).
  const auto interrupted_or_rethrow = [&] {
    stop_if_interrupted();
    throw;
  };
  std::optional<agents::EpisodeResult> episode;
  try {
    episode.emplace(agents::run_episode(simulator, *agent, opt.seed, hook));
  } catch (const Interrupted&) {
    throw;
  } catch (...) {
    interrupted_or_rethrow();
  }
  const agents::EpisodeResult& result = *episode;
  stop_if_interrupted();  // a signal after the last step's check (the hook's): a run writes nothing then
  agents::print_summary(std::cout, result, /*paper_setting=*/true);  // paper_sim_config above
  if (opt.out.empty()) return;
  // Every file is written under a temporary name first and renamed into place only once all are complete:
  // a failed write leaves none of them (nor the folders this run created).
  std::vector<std::unique_ptr<AtomicFile>> files;
  for (const auto& [path, png] : pngs) {
    files.push_back(std::make_unique<AtomicFile>(path));
    files.back()->write(png);
  }
  std::ostringstream csv;
  agents::write_trace_csv(csv, result.trace, /*with_timing=*/!opt.no_timing);
  files.push_back(std::make_unique<AtomicFile>(trace_path));
  files.back()->write(csv.str());
  if (gif) {
    try {
      // waits for ffmpeg (the GIF's encoding is about half of the run's time), unless a signal comes meanwhile:
      // then ffmpeg is killed at once, not waited for (review 33, D4)
      gif->finish([] { return InterruptScope::requested(); });
    } catch (...) {
      interrupted_or_rethrow();
    }
  }
  // The last check before the renames: a signal after the GIF's encoding ended must not end in a complete set of
  // files and exit 0.
  stop_if_interrupted();
  // All complete: only renames are left.
  if (gif) gif->commit();
  for (const auto& file : files) file->commit();
  folders->keep();
  if (gif) std::cout << "gif: " << gif_path << " (" << gif->frames() << " frames)\n";
  for (const auto& png : pngs) std::cout << "png: " << png.first << "\n";
  std::cout << "trace: " << trace_path << "\n";
}

}  // namespace

void add_run_commands(CLI::App& app) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* run_cmd = app.add_subcommand("run", "run one 60 s episode (NDE traffic, 4 lanes, 15 Hz) with an agent");
  run_cmd->add_option("--agent", opt->agent, "lgl | lattice | idm-mobil | dqn (runs lgl-dqn)")
      ->check(CLI::IsMember({"lgl", "lattice", "idm-mobil", "dqn"}))
      ->capture_default_str();
  run_cmd->add_option("--density", opt->density, "vehicles density (paper: 1.0 high, 0.5 low)")
      ->check(CLI::Range(sim::kMinDensity, sim::kMaxDensity))
      ->capture_default_str();
  run_cmd->add_option("--seed", opt->seed, "episode seed")->check(non_negative_int64())->capture_default_str();
  CLI::Option* out = run_cmd->add_option("--out", opt->out, "directory for trace.csv (and drawings); not for dqn")
                         ->check(non_empty_path());
  run_cmd->add_option("--time-budget", opt->time_budget,
                      "LGL: wall-clock budget of one reasoning call [s]; <= 0 = none (deterministic)")
      ->capture_default_str();
  run_cmd->add_option("--horizon", opt->horizon, "LGL: reasoning horizon H [steps]")
      ->capture_default_str();
  run_cmd->add_option("--lane-scope", opt->lane_scope,
                      "LGL: cars bounding the guidance area: all (spec) | nearby (current/target lane +-1)")
      ->capture_default_str();
  run_cmd->add_flag("--no-commit", opt->no_commit, "LGL: do not commit to a started lane change (re-reason on any snapshot change)");
  run_cmd->add_flag("--no-hold", opt->no_hold, "LGL: on fallback use IDM lane keeping only, not the last trajectory");
  run_cmd->add_flag("--rescue", opt->rescue,
                    "LGL: when no goal-reaching next snapshot admits a trajectory, try a lane change to another safe one before a fallback");
  run_cmd->add_option("--w3", opt->w3, "LGL: weight of U_cons (consistency) in the ranking")
      ->capture_default_str();
  constexpr const char* kNoTimingHelp =
      "trace.csv without the wall-clock cycle_ms column, so that two runs compare byte for byte";
  CLI::Option* no_timing = run_cmd->add_flag("--no-timing", opt->no_timing, kNoTimingHelp);
  run_cmd->add_option("--model", opt->model, "dqn: model file from train-dqn (the run is done by lgl-dqn)");
  CLI::Option* episodes = run_cmd->add_option("--episodes", opt->episodes, "dqn: episodes to run (lgl-dqn)");
  // `--agent dqn` hands the whole command line to lgl-dqn (libtorch stays out of lgl); its other
  // options (--env, --config, --duration, --traffic, --quiet) are accepted only for that agent.
  run_cmd->allow_extras();
  run_cmd->callback([opt, run_cmd, out, episodes, no_timing] {
    // Options that no other agent reads are refused, not silently ignored.
    if (opt->agent != "lgl")
      for (const char* lgl_only : {"--horizon", "--time-budget", "--w3", "--lane-scope", "--no-commit", "--no-hold", "--rescue"})
        if (run_cmd->get_option(lgl_only)->count() > 0)
          throw InputError(fmt::format("{}: only for --agent lgl, not {}", lgl_only, opt->agent));
    if (opt->agent == "dqn") {
      if (out->count() > 0) throw InputError("--out: not for --agent dqn (lgl-dqn writes no trace or drawings)");
      if (no_timing->count() > 0) throw InputError("--no-timing: not for --agent dqn (no trace)");
      exec_lgl_dqn();
    }
    if (episodes->count() > 0) throw InputError("--episodes: only for --agent dqn (other agents run one episode)");
    if (no_timing->count() > 0 && out->count() == 0)
      throw InputError("--no-timing: only with --out (it shapes trace.csv)");
    if (!run_cmd->remaining().empty())
      throw InputError(fmt::format("run: unknown argument '{}' (only --agent dqn forwards extra options)",
                                   run_cmd->remaining().front()));
    if (!opt->model.empty()) throw InputError("--model: only for --agent dqn");
    run(*opt);
  });

  auto demo = std::make_shared<RunOptions>();
  CLI::App* demo_cmd = app.add_subcommand("demo", "one 60 s LGL+Lattice episode at density 1.0; writes out/demo/");
  demo_cmd->add_option("--seed", demo->seed, "episode seed")->check(non_negative_int64())->capture_default_str();
  demo->out = "out/demo";  // before the option, so that --help shows it
  demo_cmd->add_option("--out", demo->out, "output directory")->check(non_empty_path())->capture_default_str();
  demo_cmd->add_option("--horizon", demo->horizon, "reasoning horizon H [steps]")
      ->capture_default_str();
  demo_cmd->add_flag("--no-timing", demo->no_timing, kNoTimingHelp);
  demo_cmd->callback([demo] { run(*demo); });
}

}  // namespace lgl::cli
