#!/usr/bin/env bash
# The installed package serves a program outside the source tree: `cmake --install` the build tree into a
# fresh prefix, then configure, build and run examples/custom_planner against it (find_package(lgl)).
# Usage: check_install.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
for f in lib/cmake/lgl/lglConfig.cmake lib/liblgl.a include/lgl/reasoning/reasoner.hpp share/lgl/preferences/pf1.pref bin/lgl; do
  [[ -e "$work/prefix/$f" ]] || { echo "not installed: $f"; exit 1; }
done
if find "$work/prefix/include" -path '*dqn*' | grep -q .; then echo "the DQN's headers (libtorch) were installed"; exit 1; fi
"$work/prefix/bin/lgl" --version
cmake -S "$src/examples/custom_planner" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
      -DCMAKE_EXPORT_COMPILE_COMMANDS=ON > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"
# The example must see the installed headers, not the source tree's (compile_commands.json: any generator).
commands="$work/build/compile_commands.json"
grep -q -- "-I$work/prefix/include\|-isystem $work/prefix/include" "$commands" || {
  echo "the example was not compiled against the installed headers"; cat "$commands"; exit 1; }
if grep -q -- "$src/src" "$commands"; then echo "the example was compiled against the source tree"; exit 1; fi
out=$("$work/build/custom_planner")
echo "$out"
grep -q '^reasoning: goal, [0-9]* next snapshots$' <<< "$out"
grep -q '^chosen: ' <<< "$out"
grep -q '^plan: t = ' <<< "$out"
rm -rf "$work"
