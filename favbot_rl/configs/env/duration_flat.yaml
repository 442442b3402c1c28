# favbot/FAVbotDurationFlat-v0: frequency + duration flattened into Discrete(5000) for DQN,
# a -> (k, j) = divmod(a, 50) -> (k + 1) kHz for (j + 1) x 100 ms.
# Keys not listed take the EnvConfig defaults, which configs/env/default.yaml spells out.
action_mode: duration_flat
