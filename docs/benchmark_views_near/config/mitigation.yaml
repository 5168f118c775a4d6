# The mitigations of configs/benchmark_near.yaml (hypotheses within 1 cm and 10 degrees, the
# paper's setup): configs/mitigation.yaml's built-in defaults except for structural noise, where
# the learned reconstruction, conditioned on the model placed by that near hypothesis, does better
# than robust_icp (docs/mitigations.md: 92 against 76 % grasp success on 25 tuning scenes).
# Absent keys keep the built-in defaults, as in configs/mitigation.yaml.

noise:
  method: reconstruction
