# HighwayEnv highway-v0 with the authors' loop: IDM traffic, 40 s, policy at 15 Hz.
duration: 40.0                # [s]
policy_frequency: 15.0        # [Hz]
traffic: idm                  # idm | nde
