# The moving target of Fig. 10c: the star is re-placed twice (three locations). It starts in
# view; every move_every_s of simulated time it jumps 15-35 cm from where it was, in any
# direction (so the robot usually has to search again). Success = reaching the third
# placement; placements_reached counts each placement reached while it was active.
# ScenarioConfig fields (favbot_rl.envs.config); keys not listed take its defaults.
distance_cm: [20.0, 40.0]     # first placement: start distance robot -> star
bearing_deg: [-25.0, 25.0]    # first placement in view (the 60 deg field of view is +-30 deg)
facing_jitter_deg: 20.0
moves: 2                      # two re-placements: three star locations
move_every_s: 60.0            # simulated seconds between re-placements
move_distance_cm: [15.0, 35.0]
