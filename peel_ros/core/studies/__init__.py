"""Offline studies on the physics: ``sweep`` (plate motion and object sweeps, Fig. 11-13, in parallel),
``optimize`` (the best plate motion under the robot's limits, section VI-B), ``plots`` (the figures and report)."""
