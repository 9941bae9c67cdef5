"""The object's tile layout: the single source of the tiles' positions and of the vision mark.

Convention (used by the physics, the renderer and the vision ground truth alike):

- The object is cut from a square grid of pitch ``l = tile_mm``; a cell is kept when its centre lies
  within ``radius_mm`` of the object centre (cheese: l = 10 mm, r = 40 mm -> 52 tiles with centre
  offsets +-5, +-15, +-25, +-35 mm).
- Grid index ``(ix, iy)`` is the cell whose centre is at ``((ix + 0.5) l, (iy + 0.5) l)`` in the
  object frame (so the four cells around the centre are (0,0), (-1,0), (0,-1), (-1,-1)).
- Tiles are ordered by (x, then y) of their centres, ascending. Every (N, ...) array of tile data in
  the project uses this order.
- The mark (``ObjectConfig.mark_tiles``, grid indices) lies along +x of the object frame at yaw 0;
  it must not be symmetric under any rotation, so the yaw is observable over the full 360 deg.
- Yaw is the rotation about the plate normal (+z) of the object relative to this layout.
"""
from __future__ import annotations

import math

import numpy as np

from peel_ros.core.physics.params import ObjectConfig


def tile_grid_indices(obj: ObjectConfig | None = None) -> np.ndarray:
    """(N, 2) int grid indices (ix, iy) of the tiles, in the layout order."""
    obj = obj or ObjectConfig()
    l, r = obj.tile_mm, obj.radius_mm
    n = int(math.ceil(r / l)) + 1
    cells = []
    for ix in range(-n, n):
        for iy in range(-n, n):
            cx, cy = (ix + 0.5) * l, (iy + 0.5) * l
            if cx * cx + cy * cy <= r * r * (1 + 1e-9):
                cells.append((ix, iy))
    cells.sort(key=lambda c: (c[0], c[1]))  # x then y ascending (x = (ix+0.5) l is monotone in ix)
    return np.asarray(cells, dtype=int).reshape(-1, 2)


def tile_layout(obj: ObjectConfig | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Tile centres in the object frame and the mark mask.

    Returns ``xy`` (N, 2) in metres (object frame, z = 0 at the object's mid-plane) and ``is_mark``
    (N,) bool. Order: sorted by (x, then y). Raises ValueError if a mark index is not a tile.
    """
    obj = obj or ObjectConfig()
    idx = tile_grid_indices(obj)
    xy = (idx.astype(float) + 0.5) * obj.tile_m
    keys = {tuple(c) for c in idx.tolist()}
    for m in obj.mark_tiles:
        if tuple(m) not in keys:
            raise ValueError(f"ObjectConfig.mark_tiles: {tuple(m)} is not a tile of {obj.name} "
                             f"(r = {obj.radius_mm} mm, l = {obj.tile_mm} mm)")
    marks = {tuple(m) for m in obj.mark_tiles}
    is_mark = np.array([tuple(c) in marks for c in idx.tolist()], dtype=bool)
    return xy, is_mark


def kabsch_2d(src: np.ndarray, dst: np.ndarray, weights: np.ndarray | None = None
              ) -> tuple[float, float, float]:
    """Best-fit 2-D rigid transform dst ~ R(yaw) src + t (least squares). Returns (tx, ty, yaw)."""
    src = np.asarray(src, float).reshape(-1, 2)
    dst = np.asarray(dst, float).reshape(-1, 2)
    if src.shape != dst.shape or len(src) < 2:
        raise ValueError(f"kabsch_2d: need matching (N>=2, 2) arrays, got {src.shape} and {dst.shape}")
    w = np.ones(len(src)) if weights is None else np.asarray(weights, float)
    w = w / w.sum()
    cs, cd = w @ src, w @ dst
    a, b = src - cs, dst - cd
    # 2-D: the optimal angle maximises sum w (a x b, a . b)
    s = float(np.sum(w * (a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])))
    c = float(np.sum(w * (a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1])))
    yaw = math.atan2(s, c)
    cy, sy = math.cos(yaw), math.sin(yaw)
    t = cd - np.array([cy * cs[0] - sy * cs[1], sy * cs[0] + cy * cs[1]])
    return float(t[0]), float(t[1]), yaw


def object_pose_2d(tile_xy_plate: np.ndarray, obj: ObjectConfig | None = None) -> tuple[float, float, float]:
    """Ground-truth object pose in the plate frame: (x_m, y_m, yaw_rad), yaw in (-pi, pi].

    ``tile_xy_plate`` (N, 2 or 3): the tile centres in the plate frame (z ignored), in layout order;
    the result is the Kabsch fit of the layout onto them (a bent sheet gets its best rigid fit).
    """
    p = np.asarray(tile_xy_plate, float)
    ref, _ = tile_layout(obj)
    if p.ndim != 2 or p.shape[0] != len(ref) or p.shape[1] < 2:
        raise ValueError(f"object_pose_2d: expected ({len(ref)}, 2|3) tile centres, got {p.shape}")
    return kabsch_2d(ref, p[:, :2])


def layout_in_plate(x: float, y: float, yaw: float, obj: ObjectConfig | None = None) -> np.ndarray:
    """(N, 2) tile centres in the plate frame for the rigid pose (x, y, yaw) (inverse of object_pose_2d)."""
    ref, _ = tile_layout(obj)
    c, s = math.cos(yaw), math.sin(yaw)
    return ref @ np.array([[c, s], [-s, c]]) + np.array([x, y])


__all__ = ["tile_grid_indices", "tile_layout", "kabsch_2d", "object_pose_2d", "layout_in_plate"]
