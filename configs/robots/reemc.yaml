# PAL Robotics REEM-C as run in the I3SA paper (Aller et al., IROS 2021).
# The model, models/reemc.lua, comes from the EUROBENCH reference PI eb_hum_bench (tests/reemc_conf/reemc.lua,
# BSD-2-Clause, "Copyright (c) 2020, Felix Aller": models/reemc.lua.LICENSE), derived from PAL Robotics' REEM-C
# description; it has no sole frames, so `sole_mount` places the soles on the ankle links.
# Another model: `i3sa analyze BAG --robot reemc --model FILE`.
name: reemc
description: PAL Robotics REEM-C (real robot), PAL walking controller (WalkSteps)
model:
  file: models/reemc.lua
  base_frame: base_link
  left_sole_frame: left_sole_link
  right_sole_frame: right_sole_link
  sole_mount:          # the Lua model lacks the sole frames: soles 0.12 m down the foot link's x axis
    left_foot: leg_left_6_link
    right_foot: leg_right_6_link
    point: [0.12, 0.0, 0.0]
    up: [-1.0, 0.0, 0.0]
    forward: [0.0, 0.0, 1.0]
leg_length: 0.8585
mass: 77.5
sole:
  left: [[-0.09, -0.06], [0.12, -0.06], [0.12, 0.08], [-0.09, 0.08]]
  right: [[-0.09, -0.08], [0.12, -0.08], [0.12, 0.06], [-0.09, 0.06]]
topics:
  joint_states: {name: /joint_states}
  left_wrench: {name: /left_ankle_ft, sensor_frame: left_sole_link}
  right_wrench: {name: /right_ankle_ft, sensor_frame: right_sole_link}
  imu: {name: /base_imu, frame: base_link}
controller:
  kind: walk_steps
step_times:        # Table I of the paper
  0.20: 1.00
  0.25: 1.00
  0.30: 1.00
  0.35: 1.04
  0.40: 1.15
protocol:
  max_ratio: 0.60
