"""Fixtures and helpers shared by the tests and the benchmarks (synthetic recordings, the simulated robot as a
child process, its ground truth, the shared REEM-C data, ROS domains), so that neither imports the other."""
