// lgl demo / lgl run: one 60 s highway episode with an agent (LGL+Lattice, Lattice, IDM+MOBIL).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "lgl/agents/episode.hpp"
#include "lgl/sim/simulator.hpp"
#include "lgl/util/error.hpp"

namespace lgl::cli {
namespace {

struct RunOptions {
  std::string agent = "lgl";
  double density = 1.0;
  std::uint64_t seed = 0;
  std::string out;  // empty: no files
  double time_budget = 0.0;  // LGL reasoning budget per call [s]; <= 0: none (deterministic)
  int horizon = 12;
  std::string lane_scope = "all";
};

void run(const RunOptions& opt) {
  if (opt.horizon < 1) throw InputError(fmt::format("--horizon: must be >= 1, got {}", opt.horizon));
  agents::AgentOptions agent_options;
  agent_options.time_budget = opt.time_budget;
  agent_options.horizon = opt.horizon;
  if (opt.lane_scope == "all") agent_options.lane_scope = guidance::LaneScope::kAllLanes;
  else if (opt.lane_scope == "nearby") agent_options.lane_scope = guidance::LaneScope::kNearbyLanes;
  else throw InputError(fmt::format("--lane-scope: expected 'all' or 'nearby', got '{}'", opt.lane_scope));
  auto agent = agents::make_agent(opt.agent, agent_options);
  const sim::SimConfig config = agents::paper_sim_config(opt.density, opt.seed);
  namespace fs = std::filesystem;
  if (!opt.out.empty()) {
    std::error_code ec;
    fs::create_directories(opt.out, ec);
    if (ec) throw InputError(fmt::format("--out: cannot create directory '{}': {}", opt.out, ec.message()));
  }
  sim::Simulator simulator(config);
  const agents::EpisodeResult result = agents::run_episode(simulator, *agent, opt.seed);
  agents::print_summary(std::cout, result);
  if (!opt.out.empty()) {
    // Write to a temporary name first so that an interrupted run leaves no half-written trace.
    const fs::path path = fs::path(opt.out) / "trace.csv";
    const fs::path tmp = fs::path(opt.out) / "trace.csv.tmp";
    {
      std::ofstream f(tmp);
      if (!f) throw InputError(fmt::format("--out: cannot write '{}'", tmp.string()));
      agents::write_trace_csv(f, result.trace);
    }
    fs::rename(tmp, path);
    std::cout << "trace: " << path.string() << "\n";
  }
}

}  // namespace

void add_run_commands(CLI::App& app) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* run_cmd = app.add_subcommand("run", "run one 60 s episode (NDE traffic, 4 lanes, 15 Hz) with an agent");
  run_cmd->add_option("--agent", opt->agent, "lgl | lattice | idm-mobil")->capture_default_str();
  run_cmd->add_option("--density", opt->density, "vehicles density (paper: 1.0 high, 0.5 low)")->capture_default_str();
  run_cmd->add_option("--seed", opt->seed, "episode seed")->capture_default_str();
  run_cmd->add_option("--out", opt->out, "directory for trace.csv (and drawings)");
  run_cmd->add_option("--time-budget", opt->time_budget,
                      "LGL: wall-clock budget of one reasoning call [s]; <= 0 = none (deterministic)")
      ->capture_default_str();
  run_cmd->add_option("--horizon", opt->horizon, "LGL: reasoning horizon H [steps]")->capture_default_str();
  run_cmd->add_option("--lane-scope", opt->lane_scope,
                      "LGL: cars bounding the guidance area: all (spec) | nearby (current/target lane +-1)")
      ->capture_default_str();
  run_cmd->callback([opt] { run(*opt); });

  auto demo = std::make_shared<RunOptions>();
  CLI::App* demo_cmd = app.add_subcommand("demo", "one 60 s LGL+Lattice episode at density 1.0; writes out/demo/");
  demo_cmd->add_option("--seed", demo->seed, "episode seed")->capture_default_str();
  demo_cmd->add_option("--out", demo->out, "output directory")->capture_default_str();
  demo->out = "out/demo";
  demo_cmd->callback([demo] { run(*demo); });
}

}  // namespace lgl::cli
