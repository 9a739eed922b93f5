// libFuzzer target: the experiment runner's input files. An input whose first byte is 'R' is a results file (the
// rest of it: lgl::experiment::read_results, then summarise and the tables, as `lgl experiment summary` does), any
// other an experiment config YAML (load_config over the Table I defaults, then validate and plan_episodes). The
// file is written to a temporary folder first, as the runner reads files. Only lgl::InputError may escape.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "lgl/experiment/experiment.hpp"
#include "lgl/util/error.hpp"

namespace ex = lgl::experiment;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("lgl_fuzz_experiment_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const bool results = size > 0 && data[0] == 'R';
  const std::filesystem::path file = dir / (results ? "results.jsonl" : "config.yaml");
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data) + (results ? 1 : 0), static_cast<std::streamsize>(size - (results ? 1 : 0)));
  }
  try {
    if (results) {
      const ex::ResultsFile f = ex::read_results(file.string());
      const auto groups = ex::summarise(f.rows);
      (void)ex::table1_markdown(groups);
      (void)ex::preferences_markdown(groups);
      (void)ex::summary_json(groups).dump();
    } else {
      const ex::ExperimentConfig c = ex::load_config(file.string(), ex::default_config(ex::Study::kTable1));
      if (c.episodes <= 1000 && c.densities.size() * c.agents.size() <= 100) (void)ex::plan_episodes(c);
    }
  } catch (const lgl::InputError&) {
  }
  return 0;
}
