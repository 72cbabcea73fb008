"""Articulated hands: a hand's own MJCF model simulated in a scene, with task-space hybrid
control per finger (`model` builds it, `backend` controls it)."""
