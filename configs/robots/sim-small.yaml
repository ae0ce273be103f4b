# A smaller simulated biped with a lower capability: something for the ranking to rank.
name: sim-small
description: Simulated small biped (i3sa sim), leg 0.55 m, capability 28 % of leg length
model:
  file: models/sim_biped_small.urdf
leg_length: 0.55
mass: 30.0
sole:
  left: [[-0.058, -0.038], [0.077, -0.038], [0.077, 0.051], [-0.058, 0.051]]
  right: [[-0.058, -0.051], [0.077, -0.051], [0.077, 0.038], [-0.058, 0.038]]
topics:
  joint_states: {name: /joint_states}
  left_wrench: {name: /left_ankle_ft, sensor_frame: left_ankle_ft_link, sole_offset: [0.0, 0.0, 0.03]}
  right_wrench: {name: /right_ankle_ft, sensor_frame: right_ankle_ft_link, sole_offset: [0.0, 0.0, 0.03]}
  imu: {name: /base_imu, frame: base_link}
  extra:
    - {name: /sim/ground_truth/com, type: geometry_msgs/msg/PointStamped, required: false}
    - {name: /sim/ground_truth/cop, type: geometry_msgs/msg/PointStamped, required: false}
    - {name: /sim/ground_truth/base, type: nav_msgs/msg/Odometry, required: false}
controller:
  kind: footsteps
  step_width: 0.10
step_times:
  0.20: 0.80
  0.30: 0.90
protocol:
  max_ratio: 0.60
sim:
  capability: 0.28
  wrench_sensor_height: 0.03
