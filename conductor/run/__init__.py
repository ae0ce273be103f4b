"""The operator's runtime: the session runner and everything it drives live (ROS link, recorder, monitor, stop line, walking adapters, recovery, autopilot, simulator process).

Nothing here imports from `conductor.results`; see docs/architecture.md.
"""
