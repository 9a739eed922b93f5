// The paper's experiments (section V): Table I (efficiency and safety) and the preference study, run as
// resumable batches of episodes whose results are appended one row per episode to a JSON Lines file.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "lgl/agents/episode.hpp"
#include "lgl/util/data_dir.hpp"

namespace lgl::experiment {

/// Which experiment a results file belongs to.
enum class Study { kTable1, kPreferences };
const char* to_string(Study study);

/// Longest episode an experiment runs [s] (27.8 h of simulated time, 1.5 million frames at 15 Hz).
inline constexpr double kMaxEpisodeDuration = 1e5;

/// Everything an experiment is configured by (defaults: the paper's section V).
struct ExperimentConfig {
  Study study = Study::kTable1;
  /// Agents by `lgl run` name: lgl (LGL+Lattice), lattice, idm-mobil, dqn (run by the lgl-dqn program).
  std::vector<std::string> agents{"lgl", "lattice", "idm-mobil"};
  std::vector<double> densities{1.0, 0.5};  ///< HighwayEnv vehicles_density [-]: 1.0 high, 0.5 low
  int episodes = 64;                        ///< episodes per (agent, density[, preference]) [-] (paper: 64)
  std::uint64_t first_seed = 1;             ///< episode i (0-based) uses seed first_seed + i, for every agent
  double duration = 60.0;                   ///< simulated length of one episode [s] (paper: 60)
  std::string out_dir = "out/table1";       ///< holds results.jsonl and summary.json
  int jobs = 1;                             ///< episodes run in parallel [-]
  // LGL+Lattice options, as `lgl run` (agents::AgentOptions).
  int horizon = agents::kLglHorizon;  ///< reasoning horizon H [steps]
  double time_budget = 0.0;  ///< wall-clock budget of one reasoning call [s]; <= 0: none (deterministic)
  double w3 = 0.0;           ///< weight of U_cons [-]
  /// Preference study: preference sets by name; "none" = no preference (the baseline), any other name
  /// N is the file <preferences_dir>/N.pref (paper: pf1..pf5).
  std::vector<std::string> preferences{"none", "pf1", "pf2", "pf3", "pf4", "pf5"};
  std::string preferences_dir = data_dir() + "/preferences";
  // DQN rows: the lgl-dqn program is run once per episode (libtorch stays out of lgl).
  std::string dqn_binary;  ///< path of lgl-dqn (never looked up on PATH); empty: lgl-dqn next to the running program
  /// DQN model file; "{density}" is replaced by the density in its shortest round-trip form, with ".0" on an
  /// integer (models/dqn_density1.0.pt, dqn_density0.5.pt, dqn_density0.25.pt).
  std::string dqn_model = "models/dqn_density{density}.pt";
};

/// The default configuration of a study (the preference study: LGL only, density 1.0, 10 episodes, as
/// the paper's volunteers watched ten one-minute episodes per preference).
ExperimentConfig default_config(Study study);

/// How validate names a config field in its messages, by key (as in the YAML file): a key that is absent is
/// named as itself. The command line names the flag that set a value (`--episodes`) or its file and key
/// ("exp.yaml: episodes").
using FieldNames = std::map<std::string, std::string>;

/// Reads a YAML config (keys as ExperimentConfig's fields; config/experiment_table1.yaml) over `base`. A
/// relative path in it (out_dir, preferences_dir, dqn_binary, dqn_model) is relative to the file's folder.
/// Throws lgl::InputError naming the file and key on an unreadable file, an unknown key or a value of the
/// wrong type. `names`, if given, gets "<path>: <key>" for each key the file sets, and the ranges are left to
/// the caller's validate(config, names) once its overrides (flags) are applied; without `names` the config
/// is validated here, each value named with the file and key that set it.
ExperimentConfig load_config(const std::string& path, ExperimentConfig base, FieldNames* names = nullptr);

/// Throws lgl::InputError naming the field if the config is unusable (unknown agent, density <= 0, ...).
void validate(const ExperimentConfig& config, const FieldNames& names = {});

/// One episode to run.
struct EpisodeSpec {
  std::string agent;
  std::string preference = "none";  ///< preference set name ("none" outside the preference study)
  double density = 1.0;             ///< [-]
  std::uint64_t seed = 0;
  double duration = 60.0;           ///< [s]
};

/// One result row: an episode's metrics (one JSON line in results.jsonl).
struct EpisodeRow {
  std::string agent;
  std::string preference = "none";
  double density = 0.0;               ///< [-]
  std::uint64_t seed = 0;
  double sim_time = 0.0;              ///< simulated time reached [s]
  int frames = 0;                     ///< simulator frames
  double mean_speed = 0.0;            ///< mean ego speed over frames [m/s]
  std::optional<double> min_ttc_front;  ///< minimum front TTC [s]; empty: never closing on a leader
  std::optional<double> min_ttc_rear;   ///< minimum rear TTC [s]; empty: never closed on by a follower
  bool crashed = false;
  bool success = false;               ///< reached the duration without crashing
  int lane_changes = 0;
  int overtakes_left = 0;             ///< cars passed with the ego on a lane left of theirs
  int overtakes_right = 0;            ///< cars passed with the ego on a lane right of theirs
  int pull_out_overtakes_left = 0;    ///< of overtakes_left, cars followed on their lane first (Pf2's pattern)
  int pull_out_overtakes_right = 0;   ///< of overtakes_right, cars followed on their lane first (Pf1's pattern)
  std::vector<double> lane_time_share;  ///< fraction of frames per lane, lane 0 = leftmost [-]
  std::optional<double> sandwiched_time;  ///< time with a close leader and close follower [s]
  int rss_violation_frames = 0;       ///< frames with R0 violated
  int lane_changes_left = -1;         ///< frames whose ego lane index decreased (-1: not measured)
  int lane_changes_right = -1;        ///< frames whose ego lane index increased (-1: not measured)
  double mean_lane = -1.0;            ///< mean ego lane index over frames [-] (-1: not measured)
  long fallback_cycles = 0;           ///< agent cycles handled by a fallback
  double wall_time = 0.0;             ///< wall-clock time of the episode [s] (not deterministic)
};

/// The row of a finished episode.
EpisodeRow make_row(const agents::EpisodeResult& result, const EpisodeSpec& spec, double wall_time);

nlohmann::json to_json(const EpisodeRow& row);
/// Throws lgl::InputError naming `where` and the field on a malformed row.
EpisodeRow row_from_json(const nlohmann::json& j, const std::string& where);

/// Runs one episode. The default (make_episode_fn) drives the simulator; tests pass fakes.
using EpisodeFn = std::function<EpisodeRow(const EpisodeSpec&)>;

/// The real episode function for `config`: builds the agent (LGL with the named preference set), runs a
/// paper_sim_config episode of spec.duration, or runs lgl-dqn for agent "dqn". Preference files are
/// parsed here, so that a bad file fails before any episode runs.
EpisodeFn make_episode_fn(const ExperimentConfig& config);

/// The episodes of `config`, in run order: agents x densities x preferences x seeds.
std::vector<EpisodeSpec> plan_episodes(const ExperimentConfig& config);

/// The part of the config that changes episode outcomes; stored as the header of results.jsonl.
nlohmann::json fingerprint(const ExperimentConfig& config);

/// Rows already in a results file. A last line without its newline (a crash while writing it) is
/// reported by `torn_tail` and ignored; any other malformed line, or a header that is not an object of scalars
/// and a `preferences` object of texts, throws lgl::InputError naming the file, line and key.
struct ResultsFile {
  nlohmann::json header;         ///< null if the file does not exist
  std::vector<EpisodeRow> rows;
  std::uintmax_t valid_bytes = 0;  ///< length of the complete lines
  bool torn_tail = false;
};
ResultsFile read_results(const std::string& path);

struct RunReport {
  int skipped = 0;           ///< episodes already in the results file
  int ran = 0;               ///< episodes run and appended now
  bool interrupted = false;  ///< `stop_requested` stopped the run before every episode had run
};

/// Polled between episodes: true asks run_experiment to start no further episode (e.g. after Ctrl-C).
using StopFn = std::function<bool()>;

/// Progress callback: called after each appended row (from the thread that ran it, under a lock).
using ProgressFn = std::function<void(const EpisodeRow&, int done, int total)>;

/// Runs every episode of `config` that is not yet in <out_dir>/results.jsonl and appends one row per
/// finished episode (written whole, flushed and fsync'd), so an interruption loses at most the running
/// episodes. Throws lgl::InputError, before running or writing anything, if the file's header differs in a
/// key (the DQN model only where DQN rows are) or gives another text for a preference set it holds, or if the
/// file cannot be appended to (then not even a new header is written, nor a torn tail cut); new
/// preference sets join the header (the file is replaced at once, rows and mode unchanged). A failed write of a
/// row throws lgl::IoError (a full disk) and nothing more is appended. An exception
/// from an episode stops the run and is rethrown (with jobs > 1 after the other running episodes have
/// finished and been written).
/// With `stop_requested`, the run starts no further episode once it returns true; the running ones finish and
/// are written (RunReport::interrupted), so the same config resumes where it stopped.
RunReport run_experiment(const ExperimentConfig& config, const EpisodeFn& episode, const ProgressFn& progress = {},
                         const StopFn& stop_requested = {});

/// Mean, sample standard deviation (n - 1, as pandas; 0 for n < 2, shown as "–") and median of the
/// finite values, and how many there were (infinite / NaN values are left out).
struct Stat {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;
  double median = 0.0;
};
Stat stat_of(const std::vector<double>& values);

/// One group of rows (agent, preference, density) turned into Table I's and the preference study's numbers.
struct GroupSummary {
  std::string agent;
  std::string preference;
  double density = 0.0;
  int episodes = 0;
  Stat speed;          ///< Table I "Ave. Speed": per-episode mean speed [m/s]
  Stat min_ttc;        ///< Table I "Min. TTC": per-episode minimum front TTC [s], episodes with a finite one
  double success_pct = 0.0;  ///< Table I "Succ.%": episodes reaching the duration without a crash [%]
  int crashes = 0;
  Stat overtakes_right, overtakes_left, lane_changes, lane_changes_left, lane_changes_right;  ///< [-]
  Stat pull_out_overtakes_right, pull_out_overtakes_left;  ///< [-]
  Stat rightmost_share, leftmost_share;  ///< fraction of time on the rightmost / leftmost lane [-]
  Stat mean_lane;                        ///< mean lane index (0 = leftmost) [-]
  Stat sandwiched_time;                  ///< [s]
  Stat rss_violation_frames;             ///< [-]
  Stat wall_time;                        ///< [s]
};

/// Groups rows (sorted: agent order lgl, lattice, dqn, idm-mobil, then others; density descending;
/// preference order none, pf1..) and summarises each group. Duplicate (agent, preference, density, seed)
/// rows count once (the first).
std::vector<GroupSummary> summarise(const std::vector<EpisodeRow>& rows);

/// Markdown tables: Table I's layout (for the rows without preference), and for preference rows the preference
/// table; each is empty ("") when it would have no row.
std::string table1_markdown(const std::vector<GroupSummary>& groups);
std::string preferences_markdown(const std::vector<GroupSummary>& groups);
nlohmann::json summary_json(const std::vector<GroupSummary>& groups);

/// Reads every *.jsonl results file in `dir` (rows from lgl and, merged, from other files such as
/// DQN runs), summarises, writes <dir>/summary.json (atomically) and returns the Markdown.
std::string summarise_dir(const std::string& dir);

}  // namespace lgl::experiment
