flag: true
count: -12
big: 9000000000
threads: 4
budget: 1000000
small: 255
ratio: 0.5
value: 1e-3
mode: "fast"
numbers: [1.5, -2, 3e2]
sizes: [1, 2, 3]
nested:
  scale: 2.5
  levels: [0, 1, 2]
dataset:
  format: tum
  intrinsics: [500, 500, 319.5, 239.5]
  gt_tolerance_s: 0.02
  fps: 30
