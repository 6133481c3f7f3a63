trajectory: {kind: file, file: path.csv}
disturbance: none
controller: {kind: linear-mpc, linear_mpc: {model: velocity-augmented}}
