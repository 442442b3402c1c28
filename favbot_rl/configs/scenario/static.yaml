# Experiment 1 of the paper (Fig. 10a/b), a static star that starts OUT of the 60 deg view.
# The star lies on the clockwise side (bearing -120..-40 deg, CCW positive), so the SEARCH
# mode (57 kHz, clockwise in place) finds it after roughly 1-10 cycles: the paper's run
# showed 4 SEARCH cycles before the star was seen. A star on the other side would need
# ~300 deg of clockwise search (~35 cycles, ~160 s) first; that case is not in this scenario.
# ScenarioConfig fields (favbot_rl.envs.config); keys not listed take its defaults.
distance_cm: [20.0, 60.0]     # start distance robot -> star
bearing_deg: [-120.0, -40.0]  # star bearing from the start heading: out of view, clockwise side
facing_jitter_deg: 20.0       # card faces the robot's start position +- this
moves: 0
