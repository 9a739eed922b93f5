// lgl train-dqn: forwarded to the lgl-dqn program (see cmd_dqn.hpp).
#include "cmd_dqn.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lgl/util/error.hpp"

namespace lgl::cli {

void exec_lgl_dqn() {
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe");
  const std::filesystem::path target = self.parent_path() / "lgl-dqn";
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (std::size_t start = 0; start < raw.size();) {
    const std::size_t end = raw.find('\0', start);
    args.push_back(raw.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (args.empty()) args.emplace_back();
  args[0] = target.string();
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(target.c_str(), argv.data());
  throw InputError("cannot run " + target.string() + " (" + std::strerror(errno) +
                   "): the DQN baseline is built only with -DLGL_WITH_TORCH=ON");
}

void add_dqn_commands(CLI::App& app) {
  auto* train = app.add_subcommand("train-dqn", "Train the DQN baseline (runs lgl-dqn; see docs/dqn.md)");
  train->prefix_command();  // every argument goes to lgl-dqn unparsed
  train->set_help_flag();   // --help too
  train->callback([] { exec_lgl_dqn(); });
}

}  // namespace lgl::cli
