"""The sheet with every tile a PyBullet rigid body of the node mass, integrated by Bullet (``sheet_backend: bullet``).

Bullet integrates the 52 tiles; Bullet's own contact is switched off (tiles and plate do not collide in Bullet)
and the paper's laws -- the joint unit, eq. (1) contact, eq. (2) friction -- are applied on top as external
forces and torques computed by the very same compiled force function the fast path uses
(:func:`peel_ros.core.physics.sheet_kernel.compute_forces`). So the two backends share the laws and differ only in the
integrator (Bullet's rigid-body update against the kernel's symplectic Euler with its exponential-map rotation).

``BulletSheet`` has the interface of :class:`peel_ros.core.physics.sheet.SheetSim` (it is one: every observation --
poses, omega_B, phase flags, plate reaction, failure checks -- is shared), and steps both the analytic plate of
eqs. (10)-(11) (``step_sinusoid``) and a plate-state stream (``step_plate``, the arm in
``peel_ros.sim.world``). Every substep crosses into PyBullet ~4 x 52 times: it runs ~50-60x slower than the
kernel (``bench/bench_backends.py speed``).
"""
from __future__ import annotations

import numpy as np
import pybullet as pb

from peel_ros.core.physics import sheet_kernel as K
from peel_ros.core.physics.params import ObjectConfig, SheetEffects, SimConfig
from peel_ros.core.physics.sheet import DivergenceError, PlateState, SheetSim


class BulletSheet(SheetSim):
    """SheetSim whose tiles are PyBullet bodies integrated by Bullet (its own DIRECT client)."""

    backend = "bullet"

    def __init__(self, obj: ObjectConfig, sim: SimConfig, plate: PlateState | None = None, seed: int | None = None,
                 params: np.ndarray | None = None, effects: SheetEffects | None = None):
        self.client = pb.connect(pb.DIRECT)
        self._bodies: list[int] = []
        try:
            super().__init__(obj, sim, plate=plate, seed=seed, params=params, effects=effects)
            self._build()
        except Exception:
            self.close()
            raise

    def _build(self) -> None:
        cid = self.client
        pb.setGravity(0, 0, 0, physicsClientId=cid)  # gravity is one of the applied forces
        pb.setPhysicsEngineParameter(fixedTimeStep=self.cfg.dt_s, numSubSteps=0, physicsClientId=cid)
        m = float(self.prm[K.P_M])
        inertia = [float(self.prm[K.P_IXX]), float(self.prm[K.P_IYY]), float(self.prm[K.P_IZZ])]
        half = [self.obj.tile_m / 2, self.obj.tile_m / 2, self.obj.thickness_m / 2]
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=cid)
        for i in range(self.n):
            # a rigid body (maximal coordinates): a floating-base btMultiBody clamps each velocity component
            # at 100 (m/s, rad/s), and tiles spin faster than that at landings (~130 rad/s measured)
            b = pb.createMultiBody(baseMass=m, baseCollisionShapeIndex=shape,
                                   basePosition=self.x[i].tolist(), baseOrientation=self.q[i, [1, 2, 3, 0]].tolist(),
                                   useMaximalCoordinates=True, physicsClientId=cid)
            # explicit mass AND inertia (changeDynamics with an inertia but no mass zeroes the mass), no Bullet
            # damping, never asleep
            pb.changeDynamics(b, -1, mass=m, localInertiaDiagonal=inertia, linearDamping=0.0, angularDamping=0.0,
                              activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=cid)
            pb.setCollisionFilterGroupMask(b, -1, 0, 0, physicsClientId=cid)  # no Bullet contact: the paper's law
            self._bodies.append(b)
        self._sync_to_bullet()

    # ---- lifecycle --------------------------------------------------------------------------------------
    def close(self) -> None:
        cid = getattr(self, "client", None)
        if cid is not None:
            try:
                if pb.isConnected(cid):
                    pb.disconnect(cid)
            except pb.error:  # pragma: no cover
                pass
        self.client = None

    def __enter__(self) -> "BulletSheet":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    def reset(self, plate: PlateState | None = None, seed: int | None = None) -> None:
        super().reset(plate, seed)
        if getattr(self, "_bodies", None):
            self._sync_to_bullet()

    # ---- Bullet <-> state ---------------------------------------------------------------------------------
    def _sync_to_bullet(self) -> None:
        R = np.zeros((3, 3))
        for i, b in enumerate(self._bodies):
            pb.resetBasePositionAndOrientation(b, self.x[i].tolist(), self.q[i, [1, 2, 3, 0]].tolist(),
                                               physicsClientId=self.client)
            K._quat_to_mat(self.q[i], R)
            pb.resetBaseVelocity(b, self.v[i].tolist(), (R @ self.wb[i]).tolist(), physicsClientId=self.client)

    def _read_from_bullet(self) -> None:
        cid = self.client
        st = [pb.getBasePositionAndOrientation(b, physicsClientId=cid) + pb.getBaseVelocity(b, physicsClientId=cid)
              for b in self._bodies]
        x = np.array([s[0] for s in st])
        qxyzw = np.array([s[1] for s in st])
        self.x[:] = x
        self.q[:, 0] = qxyzw[:, 3]
        self.q[:, 1:] = qxyzw[:, :3]
        self.v[:] = [s[2] for s in st]
        w = np.array([s[3] for s in st])
        # body-frame angular velocity: R(q)^T w
        qw, qx, qy, qz = self.q.T
        R = np.empty((self.n, 3, 3))
        R[:, 0, 0] = 1 - 2 * (qy * qy + qz * qz)
        R[:, 0, 1] = 2 * (qx * qy - qz * qw)
        R[:, 0, 2] = 2 * (qx * qz + qy * qw)
        R[:, 1, 0] = 2 * (qx * qy + qz * qw)
        R[:, 1, 1] = 1 - 2 * (qx * qx + qz * qz)
        R[:, 1, 2] = 2 * (qy * qz - qx * qw)
        R[:, 2, 0] = 2 * (qx * qz - qy * qw)
        R[:, 2, 1] = 2 * (qy * qz + qx * qw)
        R[:, 2, 2] = 1 - 2 * (qx * qx + qy * qy)
        self.wb[:] = np.einsum("nji,nj->ni", R, w)

    # ---- stepping: the same contract as SheetSim._run (kernel.run_substeps) --------------------------------
    def _run(self, nsub: int, mode: int, sp: np.ndarray, traj: np.ndarray) -> None:
        if self.client is None:
            raise RuntimeError("BulletSheet: the PyBullet client is closed")
        cid = self.client
        dt = self.cfg.dt_s
        pp, Rp, vp, wp, ap, alp = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
        flags = np.zeros(3, np.int64)
        out = self._flags
        out[0], out[1], out[2], out[3] = 0, 0, self.n, 0
        self._react[:] = 0
        t0 = self.time_s
        ok = True
        for k in range(nsub):
            t = t0 + k * dt
            if mode == 0:
                K.sinusoid_plate(t, sp, pp, Rp, vp, wp, ap, alp)
            else:
                row = traj[k]
                pp[:] = row[0:3]
                Rp[:] = row[3:12].reshape(3, 3)
                vp[:], wp[:], ap[:], alp[:] = row[12:15], row[15:18], row[18:21], row[21:24]
            K.compute_forces(self.x, self.v, self.q, self.wb, self.fslide, self.pi, self.pj, self.eloc, self.prm,
                             pp, Rp, vp, wp, ap, alp, dt, self._F, self._T, self._Rt, flags, self._react, True)
            if flags[0] == 0 and flags[1] == 0:
                out[0] = 1
            if flags[0] == 0 or flags[1] == 0:
                out[1] = 1
            out[2] = min(out[2], flags[2])
            out[3] += flags[2]
            F, T, X = self._F.tolist(), self._T.tolist(), self.x.tolist()
            for i, b in enumerate(self._bodies):
                pb.applyExternalForce(b, -1, F[i], X[i], pb.WORLD_FRAME, physicsClientId=cid)
                pb.applyExternalTorque(b, -1, T[i], pb.WORLD_FRAME, physicsClientId=cid)
            pb.stepSimulation(physicsClientId=cid)
            self._read_from_bullet()
            if not (np.isfinite(self.x).all() and np.isfinite(self.wb).all()):
                ok = False
                nsub = k + 1
                break
        self.time_s = t0 + nsub * dt
        self._last_react = self._react / max(nsub, 1)
        if not ok:
            self.failed = "diverged"
            raise DivergenceError(f"sheet integration (Bullet) diverged at t = {self.time_s:.4f} s "
                                  f"(dt = {dt:g} s, object {self.obj.name})")


__all__ = ["BulletSheet"]
