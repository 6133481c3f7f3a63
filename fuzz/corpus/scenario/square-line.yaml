trajectory: {kind: line, start_x_m: 0, heading_rad: 0.5, speed_mps: 0.1, length_m: 5}
disturbance: paper
estimator: {kind: auto}
