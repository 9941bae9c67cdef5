"""Cross-check backend: the same sheet with each tile a PyBullet rigid body carrying the node mass.

Bullet integrates the tiles; Bullet's own contact is switched off between tiles and plate and the paper's laws
(joint unit, eq. (1) contact, eq. (2) friction) are applied on top, as external forces computed by the very
same compiled force function the fast path uses (:func:`peel_ros.core.sheet_kernel.compute_forces`). It exists
to validate the fast path (test_bullet_backend.py) and to measure what the per-body-API design costs
(bench/bench_physics.py): every step crosses into PyBullet ~3 x 52 times, which is what the probe measured.
"""
from __future__ import annotations

import numpy as np
import pybullet as pb

from peel_ros.core import sheet_kernel as K
from peel_ros.core.params import DEG, ObjectConfig, PlateMotion, SheetEffects, SimConfig
from peel_ros.core.sheet import DivergenceError, SheetSim, plate_state_sinusoid


class BulletSheetSim(SheetSim):
    """SheetSim whose tiles are integrated by PyBullet (DIRECT mode, its own client)."""

    def __init__(self, obj: ObjectConfig, sim: SimConfig, seed: int | None = None,
                 effects: SheetEffects | None = None):
        self.client = pb.connect(pb.DIRECT)
        self._bodies: list[int] = []
        super().__init__(obj, sim, seed=seed, effects=effects)
        cid = self.client
        pb.setGravity(0, 0, 0, physicsClientId=cid)  # gravity is part of the applied forces
        pb.setPhysicsEngineParameter(fixedTimeStep=sim.dt_s, numSubSteps=0, physicsClientId=cid)
        m = self.prm[K.P_M]
        inertia = [self.prm[K.P_IXX], self.prm[K.P_IYY], self.prm[K.P_IZZ]]
        half = [obj.tile_m / 2, obj.tile_m / 2, obj.thickness_m / 2]
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        for i in range(self.n):
            b = pb.createMultiBody(baseMass=m, baseCollisionShapeIndex=shape,
                                   basePosition=self.x[i].tolist(), baseOrientation=self.q[i, [1, 2, 3, 0]].tolist(),
                                   physicsClientId=cid)
            # explicit mass AND inertia (changeDynamics with inertia but no mass zeroes the mass: probe pitfall)
            pb.changeDynamics(b, -1, mass=m, localInertiaDiagonal=inertia, linearDamping=0.0, angularDamping=0.0,
                              physicsClientId=cid)
            pb.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=cid)  # no Bullet contact: the paper's law
            self._bodies.append(b)
        self._sync_to_bullet()

    def close(self) -> None:
        if self.client is not None and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = None

    def __del__(self):  # pragma: no cover
        try:
            self.close()
        except Exception:
            pass

    def _sync_to_bullet(self) -> None:
        for i, b in enumerate(getattr(self, "_bodies", [])):
            pb.resetBasePositionAndOrientation(b, self.x[i].tolist(), self.q[i, [1, 2, 3, 0]].tolist(),
                                               physicsClientId=self.client)
            R = np.zeros((3, 3))
            K._quat_to_mat(self.q[i], R)
            pb.resetBaseVelocity(b, self.v[i].tolist(), (R @ self.wb[i]).tolist(), physicsClientId=self.client)

    def reset(self, plate=None, seed=None) -> None:
        super().reset(plate, seed)
        if getattr(self, "_bodies", None):
            self._sync_to_bullet()

    def step_sinusoid(self, motion: PlateMotion, n_out: int = 1, center=(0.0, 0.0, 0.0)) -> None:
        cid = self.client
        dt = self.cfg.dt_s
        flags = np.zeros(3, np.int64)
        for _ in range(n_out * self.cfg.substeps):
            for i, b in enumerate(self._bodies):
                p, q = pb.getBasePositionAndOrientation(b, physicsClientId=cid)
                v, w = pb.getBaseVelocity(b, physicsClientId=cid)
                self.x[i] = p
                self.q[i] = (q[3], q[0], q[1], q[2])
                self.v[i] = v
                K._quat_to_mat(self.q[i], self._Rt[i])
                self.wb[i] = self._Rt[i].T @ np.asarray(w)
            ps = plate_state_sinusoid(motion, self.time_s, center)
            self._react[:] = 0
            K.compute_forces(self.x, self.v, self.q, self.wb, self.fslide, self.pi, self.pj,
                             self.eloc, self.prm, ps.position, ps.rotation, ps.velocity, ps.angular_velocity,
                             ps.acceleration, ps.angular_acceleration, dt, self._F, self._T, self._Rt, flags,
                             self._react, True)
            for i, b in enumerate(self._bodies):
                pb.applyExternalForce(b, -1, self._F[i].tolist(), self.x[i].tolist(), pb.WORLD_FRAME,
                                      physicsClientId=cid)
                pb.applyExternalTorque(b, -1, self._T[i].tolist(), pb.WORLD_FRAME, physicsClientId=cid)
            pb.stepSimulation(physicsClientId=cid)
            self.time_s += dt
        for i, b in enumerate(self._bodies):
            p, q = pb.getBasePositionAndOrientation(b, physicsClientId=cid)
            v, _ = pb.getBaseVelocity(b, physicsClientId=cid)
            self.x[i], self.q[i], self.v[i] = p, (q[3], q[0], q[1], q[2]), v
        if not np.isfinite(self.x).all():
            self.failed = "diverged"
            raise DivergenceError(f"Bullet backend diverged at t = {self.time_s:.4f} s")
        self.plate = plate_state_sinusoid(motion, self.time_s, center)

    def step_plate(self, p0, p1, duration_s):  # pragma: no cover - not needed for the cross-check
        raise NotImplementedError("the Bullet cross-check backend runs the analytic plate motion only")
