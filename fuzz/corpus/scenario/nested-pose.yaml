initial_pose: [[1], 2, 3]
