# The simulated REEM-C-sized biped of `i3sa sim` (the default robot).
name: sim-reemc
description: Simulated REEM-C-sized biped (i3sa sim), capability 38 % of leg length
model:
  file: models/sim_biped.urdf
  base_frame: base_link
  left_sole_frame: left_sole_link
  right_sole_frame: right_sole_link
leg_length: 0.86
mass: 77.5
sole:
  left: [[-0.09, -0.06], [0.12, -0.06], [0.12, 0.08], [-0.09, 0.08]]
  right: [[-0.09, -0.08], [0.12, -0.08], [0.12, 0.06], [-0.09, 0.06]]
topics:
  joint_states: {name: /joint_states}
  left_wrench: {name: /left_ankle_ft, sensor_frame: left_ankle_ft_link, sole_offset: [0.0, 0.0, 0.04]}
  right_wrench: {name: /right_ankle_ft, sensor_frame: right_ankle_ft_link, sole_offset: [0.0, 0.0, 0.04]}
  imu: {name: /base_imu, frame: base_link}
  extra:
    - {name: /sim/ground_truth/com, type: geometry_msgs/msg/PointStamped, required: false}
    - {name: /sim/ground_truth/cop, type: geometry_msgs/msg/PointStamped, required: false}
    - {name: /sim/ground_truth/base, type: nav_msgs/msg/Odometry, required: false}
controller:
  kind: walk_steps
step_times:
  0.20: 1.00
  0.35: 1.04
  0.40: 1.15
  0.45: 1.20
protocol:
  max_ratio: 0.60
fall_detection:
  tilt_threshold_deg: 45
sim:
  capability: 0.38
  wrench_sensor_height: 0.04
