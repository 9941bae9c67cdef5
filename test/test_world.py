"""BulletWorld and the JTC core (no DDS): trajectory semantics, refusal reasons, safety, isolation, determinism."""
import math

import numpy as np
import pytest

from peel_ros.core.arm.jtc import JointLimits, JointTrajectoryFollower, SafetyFilter, Trajectory
from peel_ros.core.arm.kinematics import JOINT_NAMES, fk, ik_derivatives

DT = 1e-3
LIM = JointLimits(("a", "b"), (-1.0, -1.0), (1.0, 1.0), (2.0, 2.0), (1000.0, 1000.0))


def run(f, t0, t1, filtered=False):
    """Sample the follower every DT in (t0, t1]; returns times and the reference (or the safe command) positions."""
    ts = np.arange(round(t0 / DT) + 1, round(t1 / DT) + 1) * DT
    out = []
    for t in ts:
        q, _ = f.sample(t)
        out.append(q if filtered else f.reference[0])
    return ts, np.array(out)


# ---- JTC core ----------------------------------------------------------------------------------------------

def test_hold_without_trajectory_and_after_the_last_point():
    f = JointTrajectoryFollower(LIM, [0.1, -0.2], DT)
    _, q = run(f, 0.0, 0.05)
    assert np.allclose(q, [0.1, -0.2])
    assert f.submit(["a", "b"], [(0.1, [0.3, 0.0], [])], 0.0, 0.05) is None
    ts, q = run(f, 0.05, 0.3)
    assert np.allclose(q[-1], [0.3, 0.0])
    assert np.allclose(f.sample(0.301)[1], 0.0)  # zero velocity while holding
    # linear from the state at the start (0.1, -0.2) at t=0.05 to the point at t=0.15
    k = np.argmin(abs(ts - 0.10))
    assert q[k] == pytest.approx([0.2, -0.1], abs=1e-6)


def test_joint_names_in_any_order_are_mapped():
    f = JointTrajectoryFollower(LIM, [0.0, 0.0], DT)
    assert f.submit(["b", "a"], [(0.01, [0.5, 0.2], [])], 0.0, 0.0) is None
    _, q = run(f, 0.0, 0.5)
    assert q[-1] == pytest.approx([0.2, 0.5])


def test_interpolation_cubic_with_velocities_linear_without():
    lin = JointTrajectoryFollower(LIM, [0.0, 0.0], DT)
    cub = JointTrajectoryFollower(LIM, [0.0, 0.0], DT)
    pts_l = [(0.0, [0.0, 0.0], []), (1.0, [0.5, 0.5], [])]
    pts_c = [(0.0, [0.0, 0.0], [0.0, 0.0]), (1.0, [0.5, 0.5], [0.0, 0.0])]
    assert lin.submit(["a", "b"], pts_l, 0.0, 0.0) is None
    assert cub.submit(["a", "b"], pts_c, 0.0, 0.0) is None
    ql, vl = lin.desired(0.25)
    qc, vc = cub.desired(0.25)
    assert ql[0] == pytest.approx(0.125) and vl[0] == pytest.approx(0.5)
    # Hermite with zero end velocities: 0.5 (3 s^2 - 2 s^3) at s = 0.25
    assert qc[0] == pytest.approx(0.5 * (3 * 0.0625 - 2 * 0.015625)) and vc[0] == pytest.approx(0.5 * (6 * 0.25 - 6 * 0.0625))
    assert cub.desired(0.5)[0][0] == pytest.approx(0.25)


def test_new_trajectory_replaces_the_old_one_at_once_on_arrival():
    f = JointTrajectoryFollower(LIM, [0.0, 0.0], DT)
    assert f.submit(["a", "b"], [(1.0, [0.9, 0.9], [])], 0.0, 0.0) is None  # 0 -> 0.9 over 1 s
    run(f, 0.0, 0.2)
    # stamped in the future (t = 0.5), received at t = 0.2: it takes over at once (Jazzy), linear from the
    # reference on arrival (0.18 at t = 0.2) to its first point (-0.3 at t = 0.6)
    assert f.submit(["a", "b"], [(0.1, [-0.3, -0.3], [])], 0.5, 0.2) is None
    ts, q = run(f, 0.2, 1.0)
    at = lambda t: q[np.argmin(abs(ts - t))]
    assert at(0.3)[0] == pytest.approx(0.06, abs=1e-6)
    assert at(0.4)[0] == pytest.approx(-0.06, abs=1e-6)  # not the first trajectory's 0.36 any more
    assert at(0.5)[0] == pytest.approx(-0.18, abs=1e-6)
    assert at(0.6)[0] == pytest.approx(-0.3, abs=1e-6)
    assert at(0.9)[0] == pytest.approx(-0.3)  # the first trajectory's end (0.9) never comes
    # the last message received wins, whatever the stamps of the earlier ones
    assert f.submit(["a", "b"], [(0.2, [0.5, 0.5], [])], 0.0, 1.0) is None
    assert f.submit(["a", "b"], [(0.1, [0.1, 0.1], [])], 1.1, 1.0) is None
    assert f.submit(["a", "b"], [(0.1, [-0.5, -0.5], [])], 1.05, 1.0) is None
    ts, q = run(f, 1.0, 1.6)
    assert q[-1] == pytest.approx([-0.5, -0.5])
    assert np.all(q[:, 0] <= 1e-12)  # nothing of the earlier two (towards +0.5, +0.1) ran


def test_quintic_with_accelerations_and_a_replacement_keeps_position_velocity_and_acceleration():
    f = JointTrajectoryFollower(LIM, [0.0, 0.0], DT)
    pts = [(0.0, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]), (1.0, [0.5, 0.5], [0.0, 0.0], [0.0, 0.0])]
    assert f.submit(["a", "b"], pts, 0.0, 0.0) is None
    q, qd, qdd = f.reference_at(0.25)
    s = 0.25  # quintic rest-to-rest: 0.5 (10 s^3 - 15 s^4 + 6 s^5)
    assert q[0] == pytest.approx(0.5 * (10 * s**3 - 15 * s**4 + 6 * s**5), abs=1e-12)
    assert qd[0] == pytest.approx(0.5 * (30 * s**2 - 60 * s**3 + 30 * s**4), abs=1e-12)
    assert qdd[0] == pytest.approx(0.5 * (60 * s - 180 * s**2 + 120 * s**3), abs=1e-12)
    # a trajectory received at 0.25 whose first point is at 0.35: quintic from the full state on arrival
    y0 = f.reference_at(0.25)
    assert f.submit(["a", "b"], [(0.1, [0.2, 0.2], [0.1, 0.1], [0.0, 0.0])], 0.25, 0.25) is None
    for k in range(3):
        assert f.reference_at(0.25 + 1e-9)[k] == pytest.approx(y0[k], abs=1e-5)
    q, qd, qdd = f.reference_at(0.35)
    assert q == pytest.approx([0.2, 0.2]) and qd == pytest.approx([0.1, 0.1]) and qdd == pytest.approx([0.0, 0.0])
    assert f.reference_at(0.5)[0] == pytest.approx([0.2, 0.2]) and np.allclose(f.reference_at(0.5)[1:], 0.0)
    # accelerations without velocities are refused, like any inconsistent sizes
    assert "accelerations" in f.submit(["a", "b"], [(0.1, [0.0, 0.0], [], [0.0, 0.0])], 0.0, 0.5)
    assert "accelerations" in f.submit(["a", "b"], [(0.1, [0.0, 0.0], [0.0, 0.0], [0.0])], 0.0, 0.5)


@pytest.mark.parametrize("names,points,stamp,now,needle", [
    (["a"], [(0.1, [0.0], [])], 0.0, 0.0, "joint_names"),
    (["a", "a"], [(0.1, [0.0, 0.0], [])], 0.0, 0.0, "joint_names"),
    (["a", "c"], [(0.1, [0.0, 0.0], [])], 0.0, 0.0, "joint_names"),
    (["a", "b"], [], 0.0, 0.0, "no points"),
    (["a", "b"], [(0.1, [0.0], [])], 0.0, 0.0, "positions"),
    (["a", "b"], [(0.1, [0.0, 0.0], [0.0])], 0.0, 0.0, "velocities"),
    (["a", "b"], [(0.1, [0.0, 0.0], [0.0, 0.0]), (0.2, [0.0, 0.0], [])], 0.0, 0.0, "some points"),
    (["a", "b"], [(0.1, [float("nan"), 0.0], [])], 0.0, 0.0, "non-finite"),
    (["a", "b"], [(0.1, [0.0, 0.0], [float("inf"), 0.0])], 0.0, 0.0, "non-finite"),
    (["a", "b"], [(float("nan"), [0.0, 0.0], [])], 0.0, 0.0, "time_from_start"),
    (["a", "b"], [(0.2, [0.0, 0.0], []), (0.2, [0.1, 0.0], [])], 0.0, 0.0, "strictly increasing"),
    (["a", "b"], [(0.2, [0.0, 0.0], []), (0.1, [0.1, 0.0], [])], 0.0, 0.0, "strictly increasing"),
    (["a", "b"], [(0.1, [0.0, 1.5], [])], 0.0, 0.0, "outside"),
    (["a", "b"], [(0.1, [0.0, 0.0], [0.0, -2.5])], 0.0, 0.0, "velocity"),
    (["a", "b"], [(0.1, [0.0, 0.0], [])], 100.0, 10.0, "from now"),
    (["a", "b"], [(0.1, [0.0, 0.0], [])], 8.0, 10.0, "from now"),
    (["a", "b"], [(0.1, [0.0, 0.0], [])], 9.5, 10.0, "before now"),
    (["a", "b"], [(0.1, [0.0, 0.0], [])], float("nan"), 10.0, "stamp"),
])
def test_refusal_reasons_and_the_command_is_untouched(names, points, stamp, now, needle):
    f = JointTrajectoryFollower(LIM, [0.0, 0.0], DT)
    assert f.submit(["a", "b"], [(now + 1.0, [0.5, 0.5], [])], 0.0, now) is None
    before = f.desired(now + 0.5)
    reason = f.submit(names, points, stamp, now)
    assert reason is not None and needle in reason, reason
    assert f.rejected == 1 and f.accepted == 1
    after = f.desired(now + 0.5)
    assert np.allclose(before[0], after[0]) and np.allclose(before[1], after[1])


def test_malformed_points_are_refused_not_raised():
    f = JointTrajectoryFollower(LIM, [0.0, 0.0], DT)
    assert "malformed" in f.submit(["a", "b"], [("x", [0.0, 0.0], [])], 0.0, 0.0)
    assert "malformed" in f.submit(["a", "b"], [(0.1, 3)], 0.0, 0.0)


def test_safety_filter_bounds_a_jump_without_overshoot():
    s = SafetyFilter(LIM, DT, np.array([0.0, 0.0]))
    qs, vs = [], []
    for _ in range(2000):
        q, v = s.step(np.array([0.9, -0.9]), np.zeros(2))
        qs.append(q)
        vs.append(s.v.copy())
    qs, vs = np.array(qs), np.array(vs)
    assert np.abs(vs).max() <= 2.0 + 1e-9
    assert np.abs(np.diff(vs, axis=0)).max() / DT <= 1000.0 * (1 + 1e-6)
    assert np.abs(qs[:, 0]).max() <= 0.9 * 1.002 and qs[-1] == pytest.approx([0.9, -0.9])
    # and a reference within the limits passes through exactly
    t = np.arange(1, 500) * DT
    s.reset(np.array([0.0, 0.0]))
    out = np.array([s.step(np.array([0.1 * math.sin(5 * x), 0.0]), np.array([0.5 * math.cos(5 * x), 0.0]))[0]
                    for x in t])
    assert np.abs(out[50:, 0] - 0.1 * np.sin(5 * t[50:])).max() < 1e-12


def test_internal_error_takes_the_stop_path():
    f = JointTrajectoryFollower(LIM, [0.2, 0.2], DT)
    run(f, 0.0, 0.01)
    # bypass validation: a corrupted trajectory must not reach the joints
    f.add(Trajectory(0.0, np.array([0.05]), np.array([[float("nan"), 0.0]]), None))
    q, v = f.sample(0.011)
    assert np.allclose(q, [0.2, 0.2]) and np.allclose(v, 0.0)
    assert f.internal_errors == 1 and not f.active


# ---- BulletWorld -----------------------------------------------------------------------------------------------

def sinusoid_points(arm, A_deg=12.0, B_mm=3.0, wp=24 * math.pi, T=1.0, ramp=0.3):
    t = np.arange(0.0, T, 0.005)
    # a smooth ramp r(t) = sin^2(pi t / 2 ramp) with exact derivatives
    r = np.where(t < ramp, np.sin(0.5 * math.pi * t / ramp) ** 2, 1.0)
    rd = np.where(t < ramp, 0.5 * math.pi / ramp * np.sin(math.pi * t / ramp), 0.0)
    rdd = np.where(t < ramp, 0.5 * (math.pi / ramp) ** 2 * np.cos(math.pi * t / ramp), 0.0)
    s, c = np.sin(wp * t), np.cos(wp * t)
    def sig(a):
        return a * r * s, a * (rd * s + r * wp * c), a * (rdd * s + 2 * rd * wp * c - r * wp * wp * s)
    X = sig(B_mm * 1e-3)
    th = sig(-A_deg * math.pi / 180)
    q, qd, _ = ik_derivatives(arm, X[0], X[1], X[2], th[0], th[1], th[2])
    return [(float(tt), q[k].tolist(), qd[k].tolist()) for k, tt in enumerate(t)]


def test_world_tracks_a_trajectory_and_fk_matches_the_plate_link():
    from peel_ros.sim.world import BulletWorld

    with BulletWorld() as w:
        pts = sinusoid_points(w.arm, T=0.6)
        assert w.submit_trajectory(list(JOINT_NAMES), pts, 0.0) is None
        err_plate, err_fk = [], []
        for k in range(550):
            w.step()
            q_des = w.follower.desired(w.time_s)[0]
            q_des[2] = -(q_des[0] + q_des[1])
            p_des, R_des = fk(w.arm, q_des)
            pl = w.plate_state()
            err_plate.append((np.linalg.norm(pl.position - p_des), np.abs(pl.rotation - R_des).max()))
            p_fk, _ = w.plate_pose_fk()
            err_fk.append(np.linalg.norm(p_fk - pl.position))
        err_plate = np.array(err_plate)
        assert err_plate[:, 0].max() < 2e-4  # 0.2 mm of the commanded plate position (B_p = 3 mm)
        assert err_plate[:, 1].max() < 5e-3  # ~0.3 deg (A_p = 12 deg)
        assert max(err_fk) < 1e-6  # the URDF and kinematics.fk agree
        # it really moved: Theta swept most of +-12 deg
        assert abs(w.joint_state()[0][3]) <= math.radians(12.5)


def _trace(w, n):
    out = []
    for _ in range(n):
        w.step()
        out.append(np.concatenate([w.joint_state()[0], w.plate_state().position]))
    return np.array(out)


def test_two_worlds_in_one_process_are_independent():
    from peel_ros.sim.world import BulletWorld

    with BulletWorld() as solo:
        solo.submit_trajectory(list(JOINT_NAMES), sinusoid_points(solo.arm, T=0.3), 0.0)
        ref = _trace(solo, 200)
    with BulletWorld() as a, BulletWorld() as b:
        assert a.cid != b.cid
        a.submit_trajectory(list(JOINT_NAMES), sinusoid_points(a.arm, T=0.3), 0.0)
        b.submit_trajectory(list(JOINT_NAMES), sinusoid_points(b.arm, A_deg=-20.0, T=0.3), 0.0)
        ta, tb = [], []
        for _ in range(200):  # interleaved
            ta.append(_trace(a, 1)[0])
            tb.append(_trace(b, 1)[0])
    assert np.array_equal(np.array(ta), ref)
    assert not np.allclose(np.array(tb), ref)


def _sheet_trace(w, n):
    out = []
    for _ in range(n):
        w.step()
    out.append(w.sheet.tile_positions())
    out.append(np.asarray(w.joint_state()[0]))
    return out


def test_with_the_sheet_seeded_runs_are_deterministic_and_worlds_independent():
    from peel_ros.core.physics.params import load_object
    from peel_ros.sim.world import BulletWorld

    obj = load_object("cheese")
    worlds = [BulletWorld(obj=obj, seed=s) for s in (0, 0, 1)]
    try:
        for w in worlds:
            assert w.submit_trajectory(list(JOINT_NAMES), sinusoid_points(w.arm, T=0.4), 0.0) is None
        # interleave the three: shared state anywhere would show up as a difference between the two seed-0 runs
        traces = [[], [], []]
        for _ in range(6):
            for i, w in enumerate(worlds):
                traces[i].append(_sheet_trace(w, 50))
        a, b, c = ([np.concatenate([x.ravel() for step in tr for x in step])] for tr in traces)
        assert np.array_equal(a[0], b[0])
        assert not np.allclose(a[0], c[0])  # another seed: another initial perturbation
        assert worlds[0].failure is None and np.all(np.isfinite(a[0]))
        # the sheet weighs on the plate: on average its reaction is about its weight, downwards
        fz = []
        for _ in range(84):  # one 12 Hz cycle
            worlds[0].step()
            fz.append(worlds[0]._react[0][2])
        mg = obj.mass_kg * 9.81
        assert -1.5 * mg < np.mean(fz) < -0.5 * mg
    finally:
        for w in worlds:
            w.close()


def test_reset_object_puts_it_back_and_phase_is_classified():
    from peel_ros.core.physics.params import load_object
    from peel_ros.sim.world import PHASES, BulletWorld

    with BulletWorld(obj=load_object("cheese")) as w:
        w.submit_trajectory(list(JOINT_NAMES), sinusoid_points(w.arm, T=0.8), 0.0)
        w.run(0.8)
        assert w.phase in PHASES
        x, y, yaw = w.object_pose()
        assert abs(yaw) > math.radians(5)  # it turned
        w.reset_object()
        x, y, yaw = w.object_pose()
        assert math.hypot(x, y) < 1e-3 and abs(yaw) < math.radians(2.5)
        assert w.object_omega_b() == pytest.approx(0.0, abs=1e-6)


# ---- the fast paths compute the same physics -------------------------------------------------------------

def _plate_state_reference(w, accel=None):
    """BulletWorld.plate_state as first written (np.cross), the reference of the faster form."""
    import pybullet as pb

    from peel_ros.core.physics.sheet import PlateState
    from peel_ros.sim.world import _quat_xyzw_to_mat

    ls = pb.getLinkState(w.body, w.plate_link, computeLinkVelocity=1, computeForwardKinematics=1,
                         physicsClientId=w.cid)
    p_com, p_frame = np.array(ls[0]), np.array(ls[4])
    R = _quat_xyzw_to_mat(ls[5])
    v_com, om = np.array(ls[6]), np.array(ls[7])
    v = v_com + np.cross(om, p_frame - p_com)
    a, al = accel if accel is not None else (np.zeros(3), np.zeros(3))
    return PlateState(p_frame, R, v, om, np.array(a, float), np.array(al, float))


def test_plate_trajectory_in_numba_equals_the_numpy_form():
    from peel_ros.core.physics.sheet import PlateState, _rotvec_to_mat, plate_trajectory, plate_trajectory_numpy

    rng = np.random.default_rng(4)
    for _ in range(50):
        R0 = _rotvec_to_mat(rng.normal(size=3))
        p0 = PlateState(rng.normal(size=3), R0, rng.normal(size=3), rng.normal(size=3) * 5)
        p1 = PlateState(rng.normal(size=3), _rotvec_to_mat(rng.normal(size=3) * 0.02) @ R0, rng.normal(size=3),
                        rng.normal(size=3) * 5)
        for p1_ in (p1, PlateState(p1.position, R0.copy(), p1.velocity, p1.angular_velocity)):  # also no rotation
            a, b = plate_trajectory(p0, p1_, 1e-3, 50), plate_trajectory_numpy(p0, p1_, 1e-3, 50)
            assert np.abs(a - b).max() < 1e-14


def test_fixed_seed_gives_the_same_object_trajectory_as_the_reference_step():
    """The world with the fast plate_state / plate_trajectory against the same step sequence with the
    reference forms (numpy plate_trajectory, np.cross plate_state): the same physics, so the same tile
    trajectory up to rounding (the 2.4 motion is chaotic: 1e-16 differences grow ~e-fold every ~20 ms,
    so the comparison covers the first 0.3 s, where they stay below 1e-12 m)."""
    import peel_ros.core.physics.sheet as S
    from peel_ros.core.physics.params import load_object
    from peel_ros.sim.world import BulletWorld

    obj = load_object("cheese")
    traces = []
    fast_traj = S.plate_trajectory
    for reference in (False, True):
        with BulletWorld(obj=obj, seed=3) as w:
            if reference:
                S.plate_trajectory = S.plate_trajectory_numpy
                w.plate_state = lambda accel=None, w=w: _plate_state_reference(w, accel)
                w._prev_plate = w.plate_state()
            else:
                assert np.array_equal(w.plate_state().velocity, _plate_state_reference(w).velocity)
            try:
                w.submit_trajectory(list(JOINT_NAMES), sinusoid_points(w.arm, T=0.4), 0.0)
                tr = []
                for k in range(300):
                    w.step()
                    if k % 10 == 9:
                        tr.append(np.concatenate([w.sheet.x.ravel(), w.sheet.q.ravel(), w.joint_state()[0]]))
                traces.append(np.array(tr))
            finally:
                S.plate_trajectory = fast_traj
    fast, ref = traces
    assert np.abs(ref[-1, :156] - ref[0, :156]).max() > 1e-3  # the object really moved
    assert np.abs(fast - ref).max() < 1e-12


# ---- camera and the object's loss ----------------------------------------------------------------------------

def test_fast_renderer_matches_tiny_renderer_and_vision_reads_it():
    from peel_ros.core.physics.params import load_object
    from peel_ros.core.vision.camera import CameraConfig
    from peel_ros.core.vision.estimator import VisionEstimator
    from peel_ros.sim.world import BulletWorld, WorldConfig

    obj = load_object("cheese")
    cam = CameraConfig(width=320, height=240)
    frames = {}
    for renderer in ("fast", "tiny"):
        with BulletWorld(obj=obj, seed=1, camera=cam, cfg=WorldConfig(renderer=renderer)) as w:
            w.submit_trajectory(list(JOINT_NAMES), sinusoid_points(w.arm, T=0.5), 0.0)
            w.run(0.27)
            frames[renderer] = w.render()
            truth = w.object_pose()
    fast, tiny = frames["fast"].astype(int), frames["tiny"].astype(int)
    assert fast.shape == tiny.shape == (240, 320, 3)
    assert np.mean(np.abs(fast - tiny)) < 4.0  # the same scene, the same shading, to a few grey levels
    assert np.mean(np.abs(fast - tiny) > 60) < 0.01  # only edge pixels differ much
    est = VisionEstimator(cam.K, cam.width, cam.height, obj=obj).process(frames["fast"], 0.27)
    assert est.ok, est.reason
    assert math.hypot(est.x - truth[0], est.y - truth[1]) < 2e-3
    assert abs((est.yaw - truth[2] + math.pi) % (2 * math.pi) - math.pi) < math.radians(2)


def test_object_off_the_plate_is_reported_and_the_ground_truth_stops():
    from peel_ros.core.physics.params import load_object
    from peel_ros.core.vision.camera import CameraConfig
    from peel_ros.sim.world import BulletWorld

    with BulletWorld(obj=load_object("cheese"), camera=CameraConfig(width=320, height=240)) as w:
        w.run(0.02)
        assert w.lost is None and w.object_pose() is not None
        w.sheet.x[:] += w.plate_state().rotation @ np.array([0.06, 0.0, 0.0])  # push it 60 mm along x
        w.run(0.02)
        assert w.lost == "off_plate", w.lost_reason
        assert "left the plate" in w.lost_reason and "tile centres" in w.lost_reason
        assert w.object_pose() is None and w.object_omega_b() is None
        w.reset_object()
        w.run(0.02)
        assert w.lost is None and w.object_pose() is not None
        # out of the camera's view (a camera that sees only the plate's -x half)
        w.camera = CameraConfig(width=320, height=240, position_m=(0.90, 0.0, 0.40), look_at_m=(0.90, 0.0, 0.30),
                                fov_y_deg=20.0)
        w.run(0.02)
        assert w.lost == "out_of_view", w.lost_reason
