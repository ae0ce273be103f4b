"""The EUROBENCH reference-PI mode: `run_i3sa`, a drop-in for eb_hum_bench's PI computation (issue 26).

It reads the reference's inputs (robot.yaml, Lua or URDF model, pos/vel/acc/trq/ftl/ftr CSVs, gaitEvents.yaml)
and writes its 106 PI files with its names, types, shapes and semantics — its phase split and cropping, its
per-sample statistics, and its bugs where it has them (docs/eurobench-pi.md lists each). i3sa's own indicators
and Table II output (`analysis.indicators`, `analysis.pi_export`) are not touched by this mode.

One module per PI family (`cop`, `capture_point`, `fpe`, `zmp`, `com`, `base_orientation`, `foot_velocity`,
`distance`, `ground_reaction_forces`, `vertical_impact`, `residual_forces`; the four BoS-distance families share
`bos_distance`), built on `robot_yaml` (the robot file), `gait_split` (phases, cropping, steps), `statistics`
(per-step figures), `samples` (per-sample model quantities), `run_inputs` (one run read and evaluated), `run`
(every family, then the files), `documents` (the YAML text) and `cli` (the two call forms).
"""
