# favbot/FAVbotModes-v0: the paper's 4 registered motion modes as the action space,
# Discrete(4): i -> STRAIGHT, LEFT, RIGHT, SEARCH (actuation.Mode order) of the actuation
# table modes_table (configs/actuation/<name>.yaml or a YAML path): that mode's registered
# frequency for its registered duration. Keys not listed take the EnvConfig defaults, which
# configs/env/default.yaml spells out (observation: pixels | class | bearing among them).
action_mode: modes
modes_table: set1
