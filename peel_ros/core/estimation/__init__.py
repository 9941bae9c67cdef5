"""Estimating an object's parameters: ``viscoelastic`` (bending and compression tests, section V, eqs. 3-9)."""
