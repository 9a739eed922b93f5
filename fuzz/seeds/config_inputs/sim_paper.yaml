# The paper's experiment: 60 s episodes, NDE traffic, one ego decision per simulation frame (15 Hz),
# continuous commands clipped to the authors' +-10 m/s^2 and +-pi/4.
lanes: 4                      # [-]
vehicles_count: 50            # [-]
density: 1.0                  # "high" density [-] (the paper's "low" is 0.5)
duration: 60.0                # [s]
simulation_frequency: 15.0    # [Hz]
policy_frequency: 15.0        # [Hz]
traffic: nde                  # idm | nde
seed: 0                       # [-]
ego_initial_speed: 25.0       # [m/s]
max_acceleration: 10.0        # [m/s^2]
max_steering: 0.7853981633974483  # [rad]
