# favbot/FAVbotDuration-v0: the policy picks frequency AND actuation duration,
# MultiDiscrete([100, 50]): (k, j) -> (k + 1) kHz for (j + 1) x 100 ms (the firmware's unit).
# Keys not listed take the EnvConfig defaults, which configs/env/default.yaml spells out.
action_mode: duration
