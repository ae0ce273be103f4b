"""Reusable TUI widgets, one per module."""
