{flag: false, numbers: [], nested: {levels: [4]}, dataset: {format: auto, fov_deg: 60}}
