"""Articulated hands: a hand's own MJCF model simulated in a scene, with task-space hybrid
control per finger (`mount` builds it, `backend` controls it,
`simulated` is the profile it offers)."""
