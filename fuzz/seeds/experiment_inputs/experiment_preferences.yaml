# `lgl experiment preferences --config config/experiment_preferences.yaml`: the preference study (section V-B).
# Command-line flags override these keys; see docs/experiment.md. A relative path here is relative to
# this file's folder (config/), so the file works from any working directory.
agents: [lgl]                      # the study runs LGL+Lattice only [-]
densities: [1.0]                   # HighwayEnv vehicles_density [-]
episodes: 10                       # episodes per preference set [-] (paper: ten one-minute episodes each)
first_seed: 1                      # episode i (0-based) uses seed first_seed + i, the same for every set [-]
duration: 60.0                     # simulated length of one episode [s] (paper: one minute)
out_dir: ../out/preferences        # results.jsonl and summary.json [path]
jobs: 1                            # episodes run in parallel [-]
horizon: 8                         # LGL reasoning horizon H [steps]
time_budget: 0.0                   # LGL wall-clock budget per reasoning call [s]; <= 0: none (deterministic)
w3: 0.0                            # LGL weight of U_cons [-]
preferences_dir: ../data/preferences  # where <name>.pref lives [path]
preferences: [none, pf1, pf2, pf3, pf4, pf5]  # sets to run; "none" = the baseline without preferences [-]
dqn_binary: ""                     # unused here (no dqn) [path]
dqn_model: ../models/dqn_density{density}.pt  # unused here [path]
