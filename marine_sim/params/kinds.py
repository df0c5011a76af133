"""The names of the marine world's things, shared by parameters, sensor, belief and traces."""

from __future__ import annotations

__all__ = ["CLASSES", "KINDS", "LABELS"]

KINDS = ("target", "mine", "object", "clutter")
"""Physical entity kinds (index = kind code)."""
LABELS = ("clutter", "target", "mine", "object")
"""What the sensor can report for a detection (index = label code)."""
CLASSES = ("nothing", "target", "mine", "object")
"""The belief's classes; ``nothing`` is clutter or an empty spot (a false alarm)."""
