# `lgl experiment table1 --config config/experiment_table1.yaml`: the paper's Table I (section V-A).
# Command-line flags override these keys; see docs/experiment.md. A relative path here is relative to
# this file's folder (config/), so the file works from any working directory.
agents: [lgl, lattice, idm-mobil]  # lgl (LGL+Lattice) | lattice | idm-mobil | dqn (needs lgl-dqn, -DLGL_WITH_TORCH=ON)
densities: [1.0, 0.5]              # HighwayEnv vehicles_density [-]: 1.0 = paper's "high", 0.5 = "low"
episodes: 64                       # episodes per agent and density [-] (paper: 64)
first_seed: 1                      # episode i (0-based) uses seed first_seed + i, the same for every agent [-]
duration: 60.0                     # simulated length of one episode [s] (paper: 60)
out_dir: ../out/table1             # results.jsonl (one row per episode) and summary.json [path]
jobs: 1                            # episodes run in parallel [-] (2 cores here, shared)
horizon: 8                         # LGL reasoning horizon H [steps] (`lgl run` default)
time_budget: 0.0                   # LGL wall-clock budget per reasoning call [s]; <= 0: none (deterministic)
w3: 0.0                            # LGL weight of U_cons in the ranking [-]
preferences_dir: ../data/preferences  # preference study only: <name>.pref files [path]
preferences: [none, pf1, pf2, pf3, pf4, pf5]  # preference study only: sets to run ("none" = baseline) [-]
dqn_binary: ""                     # dqn: the lgl-dqn program [path, not looked up on PATH]; empty: next to lgl
dqn_model: ../models/dqn_density{density}.pt  # dqn: model file, {density} -> 1.0 / 0.5 [path]
