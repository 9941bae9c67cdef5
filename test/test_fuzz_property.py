"""Generated hostile input to every subscriber of the nodes (test/fuzz_cases.py; ~100 messages each, the same
code path as bench/bench_fuzz.py's >= 1,000): no node dies, nothing non-finite is published, every good
message is served and the node refuses exactly the bad ones (its /diagnostics counters)."""
import pytest

pytestmark = pytest.mark.ros

import fuzz_cases as F  # noqa: E402

N = 100


def _common(r):
    assert r["alive"], r["proc"].output()[-3000:]
    assert r["nonfinite_outputs"] == 0, r["nonfinite_detail"]
    assert r["refused"] == r["bad_sent"], (r["refused"], r["bad_sent"], r["kinds"], r["proc"].output()[-3000:])
    assert r["accepted"] == r["good_sent"], (r["accepted"], r["good_sent"], r["proc"].output()[-3000:])
    assert r["bad_sent"] > 0.4 * r["sent"] and r["good_sent"] > 0.1 * r["sent"]


def test_sim_robot_trajectory_input(ros):
    r = F.fuzz_sim_robot(ros, N, seed=1)
    _common(r)
    assert r["good_served"], r["final_target_error_rad"]
    assert len(r["kinds"]) > 15  # wide coverage of the mutation operators even in a short run


def test_trajectory_generator_joint_states(ros):
    r = F.fuzz_trajectory_generator(ros, N, seed=2)
    _common(r)
    assert r["good_served"], r["start_message"]
    assert r["callback_errors"] == 0


def test_vision_images_and_camera_info(ros):
    r = F.fuzz_vision(ros, N, N // 2, seed=3)
    _common(r)
    assert r["images_refused"] == r["images_bad_sent"] and r["infos_refused"] == r["infos_bad_sent"]
    assert r["frames_processed"] == r["images_good_sent"] and r["dropped_queue"] == 0
    assert r["processing_errors"] == 0 and r["callback_errors"] == 0
    assert r["poses_published"] >= 0.5 * r["images_good_sent"]  # good frames give estimates


def test_clock_subscription_survives(ros):
    r = F.fuzz_clock(ros, N, seed=4)
    assert r["alive"], [p.output()[-2000:] for p in r["procs"]]
    assert r["nonfinite_outputs"] == 0, r["nonfinite_detail"]
    # a negative /clock makes rclpy raise: counted, never fatal (best effort depth 1: at most one each)
    assert 0 < r["refused_by_rclpy"] <= 2 * r["negative_sent"]
