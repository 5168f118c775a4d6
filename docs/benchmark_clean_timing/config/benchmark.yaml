scenes:
  per_case: 50
  cases: [none]
methods: [icp, posetriage]
models:
  detector_threshold: 0.7
scoring:
  grasp: false
