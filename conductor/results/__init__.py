"""The lab lead's results: stored analysis, queries, ranking, reports and the EUROBENCH export.

Nothing here imports from `conductor.run`; see docs/architecture.md.
"""
