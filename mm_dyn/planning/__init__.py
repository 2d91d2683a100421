"""Null-space multi-task motion planning (Section 3)."""
