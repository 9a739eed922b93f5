// Hand-off to the separate `lgl-dqn` program (libtorch), so that `lgl` itself never loads libtorch.
#pragma once

namespace lgl::cli {

/// Replaces this process by `lgl-dqn` (next to /proc/self/exe) with this process's exact arguments
/// (read from /proc/self/cmdline), e.g. `lgl run --agent dqn --model M` -> `lgl-dqn run --agent dqn
/// --model M`. Returns only by throwing lgl::InputError when lgl-dqn is missing (built without torch).
[[noreturn]] void exec_lgl_dqn();

}  // namespace lgl::cli
