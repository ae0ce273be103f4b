"""Offline analysis of I3SA recordings: recording -> trial data -> events -> indicators -> aggregates -> results.

`__version__` stamps every stored analysis run; bump it whenever a change alters any result, so that a
re-analysis is kept apart from the old one and the newest is used for ranking.
"""

__version__ = "0.4.0"
