"""Choose the sheet's integrator by name (``SimConfig.sheet_backend``): the compiled kernel or Bullet.

- ``kernel``: :class:`peel_ros.core.physics.sheet.SheetSim`, the 52 tiles integrated in one compiled loop (fast path);
- ``bullet``: :class:`peel_ros.sim.bullet_sheet.BulletSheet`, every tile a PyBullet body integrated by Bullet
  under the same laws (the same force function), ~50-60x slower.

Both have the same interface (reset, step_sinusoid, step_plate, the observations, check_failure); a
``BulletSheet`` holds a PyBullet client: call ``close()`` (or use it as a context manager) when done.
"""
from __future__ import annotations

from peel_ros.config import ConfigError
from peel_ros.core.physics.params import SHEET_BACKENDS, ObjectConfig, SheetEffects, SimConfig
from peel_ros.core.physics.sheet import PlateState, SheetSim


def make_sheet(backend: str | None, obj: ObjectConfig, sim: SimConfig, plate: PlateState | None = None,
               seed: int | None = None, effects: SheetEffects | None = None) -> SheetSim:
    """A sheet simulator of the named backend (None: ``sim.sheet_backend``); an unknown name is a ConfigError
    naming the field."""
    name = sim.sheet_backend if backend is None else backend
    if name == "kernel":
        return SheetSim(obj, sim, plate=plate, seed=seed, effects=effects)
    if name == "bullet":
        from peel_ros.sim.bullet_sheet import BulletSheet

        return BulletSheet(obj, sim, plate=plate, seed=seed, effects=effects)
    raise ConfigError(f"sheet_backend: unknown backend {name!r}; choose one of {', '.join(SHEET_BACKENDS)}")


def close_sheet(sheet) -> None:
    """Release what a sheet holds (the Bullet client); a no-op for the kernel."""
    close = getattr(sheet, "close", None)
    if close is not None:
        close()


__all__ = ["make_sheet", "close_sheet", "SHEET_BACKENDS"]
