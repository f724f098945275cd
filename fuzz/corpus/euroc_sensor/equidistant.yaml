%YAML:1.0
T_BS:
  cols: 4
  rows: 4
  data: [1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
rate_hz: 20
resolution: [512, 512]
camera_model: pinhole
intrinsics: [190.97, 190.97, 254.93, 256.89]
distortion_model: equidistant
distortion_coefficients: [0.0034, 0.0007, -0.0020, 0.0002]
