"""The robot configs shipped with i3sa: `robots/*.yaml` and their model files in `robots/models/` (package data)."""
