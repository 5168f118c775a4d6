# posetriage demo (scripts/bootstrap.sh demo): the benchmark of configs/benchmark.yaml, short: a
# few scenes per error case on the built-in objects with the shipped models. Minutes on 2 cores.

scenes:
  config: configs/demo_scenes.yaml
  per_case: 5
  objects: [cracker_box, sugar_box, tomato_soup_can]
  seed: 90000
