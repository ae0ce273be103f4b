"""The simulated robot end to end: `python -m sim` in its own process, commanded and heard over real DDS.

Checks the done-when criteria of the sim issue on the recorded topics: distance walked, touch-downs by the
10 N rule, weight at rest, CoP and CoM from the sensor data against the ground truth, stop, reset, refusals
and an end-to-end fall. Runs at reduced rates and several times real time.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
import pytest

from testkit.sim_process import CONFIGS, STOP_GRACE_S, SimListener, ready, sim_config, start_sim

pytestmark = [pytest.mark.ros, pytest.mark.slow]

RATES = {"joint_states": 50.0, "wrench": 100.0, "imu": 50.0}
SPEED = 3.0
MODEL = CONFIGS / "models" / "sim_biped.urdf"
SENSOR_HEIGHT = 0.04


@pytest.fixture(scope="module")
def sim(tmp_path_factory, request):
    """One sim process (sim-reemc at reduced rates) and one listener for the module."""
    env = request.getfixturevalue("ros_env_module")
    config = sim_config(tmp_path_factory.mktemp("sim"), rates=RATES, seed=3)
    proc = start_sim(config, env, speed=SPEED)
    ready(proc)
    listener = SimListener(proc.domain)
    listener.check_alone()
    listener.wait_status("idle", 30.0)
    yield proc, listener
    listener.close()
    assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())


@pytest.fixture(scope="module")
def ros_env_module():
    import os

    env = dict(os.environ)
    env["PYTHONUNBUFFERED"] = "1"
    return env


def touch_downs(fz: np.ndarray) -> int:
    """Touch-downs by the 10 N rule: samples where F_z reaches 10 N after a sample below."""
    c = fz >= 10.0
    return int(np.sum(c[1:] & ~c[:-1]))


def stamp_in(message: str) -> int:
    """The sim stamp (ns) a command reply names ("... stamp N: ...")."""
    return int(message.split("stamp ")[1].split(":")[0])


def walk(listener: SimListener, nsteps: int, step_length: float, step_time: float) -> int:
    """Command a walk; returns a stamp (ns) heard before its first sample (the walk is planned first)."""
    listener.set_walk(nsteps, step_length, step_time)
    since = listener.latest_stamp("/sim/ground_truth/base")
    reply = listener.trigger("/walking_controller/start")
    assert reply.success and reply.message.startswith("planning"), reply.message
    return since


def wait_held(listener: SimListener, after: int) -> None:
    """Wait until the listener has heard the robot held still (exactly zero base twist) after stamp `after`."""
    def held() -> bool:
        stamps, base = listener.snapshot("/sim/ground_truth/base", after)
        return len(stamps) > 0 and not np.any(base[-1, 7:13])
    listener.wait_for(held, 60.0, "the robot held still")


def stop_again_until_at_rest(listener: SimListener, period: float = 0.05) -> list[str]:
    """Call stop every `period` s while the robot walks (a stop is under way): the replies."""
    replies = []
    while listener.status == "walking":
        reply = listener.trigger("/walking_controller/stop")
        assert reply.success, reply.message
        replies.append(reply.message)
        time.sleep(period)
    return replies


def common(a_stamps: np.ndarray, b_stamps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices into a and b of the stamps both have."""
    _, ia, ib = np.intersect1d(a_stamps, b_stamps, return_indices=True)
    return ia, ib


def test_walk_distance_touchdowns_weight_cop_com(sim):
    proc, listener = sim
    since = walk(listener, 10, 0.20, 1.0)
    listener.wait_status("walking", 10.0)
    refused = listener.trigger("/walking_controller/start")
    assert not refused.success and "walking" in refused.message
    listener.wait_status("done", 60.0)
    wait_held(listener, since + int(1e9))
    end = listener.latest_stamp("/joint_states")
    listener.wait_for(lambda: listener.latest_stamp("/left_ankle_ft") > end + int(0.6e9), 10.0, "rest after done")

    # Ten steps of 0.20 m (ankles 0.20 m apart in every double support) from feet side by side end with the
    # feet 0.20 m apart and the base between them: (10 - 1/2) x 0.20 m = 1.90 m, the -5 % edge of 2.0 m.
    bs, base = listener.snapshot("/sim/ground_truth/base", since)
    moved = base[-1, 0] - base[0, 0]
    assert abs(moved - 9.5 * 0.20) < 0.01, moved
    assert abs(base[-1, 1] - base[0, 1]) < 0.01

    ls, left = listener.snapshot("/left_ankle_ft", since)
    rs, right = listener.snapshot("/right_ankle_ft", since)
    n = min(len(ls), len(rs))
    assert np.array_equal(ls[:n], rs[:n])
    assert touch_downs(left[:n, 2]) + touch_downs(right[:n, 2]) == 10

    model = pin.buildModelFromUrdf(str(MODEL), pin.JointModelFreeFlyer())
    data = model.createData()
    weight = sum(i.mass for i in model.inertias) * 9.81
    rest = slice(n - 50, n)
    total = left[rest, 2] + right[rest, 2]
    assert abs(np.mean(total) - weight) <= 0.02 * weight

    js, jrows = listener.snapshot("/joint_states", since)
    assert listener.joint_names == list(model.names)[2:]
    nj = model.nq - 7
    ia, ib = common(js, bs)
    q = np.hstack([base[ib, :7], jrows[ia, :nj]])
    com_s, com = listener.snapshot("/sim/ground_truth/com", since)
    _, ic = common(js[ia], com_s)
    ia, ib = ia[: len(ic)], ib[: len(ic)]
    errors = []
    for k in range(0, len(ic)):
        c = pin.centerOfMass(model, data, q[k])
        errors.append(np.linalg.norm(c - com[ic[k]]))
    assert max(errors) < 0.005, max(errors)

    # CoP from the two wrenches: sensor poses from the recorded kinematics, moments moved to the ground.
    lf, rf = model.getFrameId("left_ankle_ft_link"), model.getFrameId("right_ankle_ft_link")
    cop_s, cop = listener.snapshot("/sim/ground_truth/cop", since)
    iq, iw = common(js[ia], ls[:n])
    _, ig = common(ls[:n][iw], cop_s)
    cop_err = []
    for k in range(len(ig)):
        pin.framesForwardKinematics(model, data, q[iq[k]])
        f_tot, m_tot = np.zeros(3), np.zeros(3)
        for fid, w in ((lf, left[iw[k]]), (rf, right[iw[k]])):
            pose = data.oMf[fid]
            f = pose.rotation @ w[:3]
            m = pose.rotation @ w[3:]
            f_tot += f
            m_tot += m + np.cross(pose.translation, f)
        measured = np.array([-m_tot[1] / f_tot[2], m_tot[0] / f_tot[2]])
        cop_err.append(np.linalg.norm(measured - cop[ig[k], :2]))
    assert len(cop_err) > 500
    assert max(cop_err) < 0.005, max(cop_err)
    assert listener.frames["/left_ankle_ft"] == "left_ankle_ft_link"
    assert listener.frames["/right_ankle_ft"] == "right_ankle_ft_link"
    assert listener.frames["/base_imu"] == "base_link"


def test_stop_halts_within_one_step_and_reset_returns_to_start(sim):
    proc, listener = sim
    reset = listener.trigger("/walking_controller/reset")
    assert reset.success, reset.message
    listener.wait_status("idle", 10.0)
    since = walk(listener, 10, 0.20, 1.0)
    listener.wait_status("walking", 10.0)
    time.sleep(3.0 / SPEED)
    reply = listener.trigger("/walking_controller/stop")
    assert reply.success, reply.message
    stop_at = stamp_in(reply.message)
    again = stop_again_until_at_rest(listener)
    assert not any("re-planned" in m for m in again), again
    for m in again:
        if m.startswith("already stopping: at rest from stamp"):
            assert stamp_in(m) > stop_at
    listener.wait_status("done", 30.0)
    wait_held(listener, stop_at)
    ls, left = listener.snapshot("/left_ankle_ft", since)
    rs, right = listener.snapshot("/right_ankle_ft", since)
    n = min(len(ls), len(rs))
    after = ls[:n] >= stop_at
    k = int(np.argmax(after))
    before = touch_downs(left[:k, 2]) + touch_downs(right[:k, 2])
    late = touch_downs(left[k - 1:n, 2]) + touch_downs(right[k - 1:n, 2])
    assert 1 <= late <= 2, reply.message
    assert before + late < 10
    bs, base = listener.snapshot("/sim/ground_truth/base", stop_at)
    still = np.nonzero(np.all(base[:, 7:13] == 0.0, axis=1))[0]
    assert (bs[still[0]] - stop_at) / 1e9 < 2 * 1.0 + 3.0, "not at rest within the step and the final settling"

    _, base = listener.snapshot("/sim/ground_truth/base", since)
    moving = np.nonzero(np.any(base[:, 7:13] != 0.0, axis=1))[0]
    assert len(moving) and moving[0] > 0, "no sample of the robot standing before the walk"
    start_x = base[moving[0] - 1, 0]
    reply = listener.trigger("/walking_controller/reset")
    assert reply.success, reply.message
    listener.wait_status("idle", 10.0)

    def back_at_start() -> bool:
        _, b = listener.snapshot("/sim/ground_truth/base", since)
        return abs(b[-1, 0] - start_x) < 1e-6
    listener.wait_for(back_at_start, 30.0, "the base back at the start")
    t_reset = listener.latest_stamp("/sim/ground_truth/base")
    listener.wait_for(lambda: listener.latest_stamp("/sim/ground_truth/base") > t_reset + int(0.5e9), 10.0, "rest")
    _, after_reset = listener.snapshot("/sim/ground_truth/base", t_reset)
    assert np.all(np.abs(after_reset[:, 0] - start_x) < 1e-6)
    assert np.all(np.linalg.norm(after_reset[:, 7:10], axis=1) < 1e-9)


def test_stop_and_reset_when_idle_are_harmless(sim):
    proc, listener = sim
    assert listener.trigger("/walking_controller/reset").success
    listener.wait_status("idle", 10.0)
    reply = listener.trigger("/walking_controller/stop")
    assert reply.success and "not walking" in reply.message


def tilt_of(listener: SimListener, since: int) -> tuple[np.ndarray, np.ndarray]:
    """Stamps and base tilts (degrees from upright) of the IMU samples heard after stamp `since`."""
    stamps, imu = listener.snapshot("/base_imu", since)
    rot = np.array([pin.Quaternion(np.array(r[:4])).toRotationMatrix() for r in imu]).reshape(-1, 3, 3)
    return stamps, np.degrees(np.arccos(np.clip(rot[:, 2, 2], -1.0, 1.0)))


def test_fall_end_to_end(tmp_path, ros_env):
    config = sim_config(tmp_path, rates=RATES, capability=0.2, seed=1)
    proc = start_sim(config, ros_env, speed=SPEED)
    listener = None
    try:
        ready(proc)
        listener = SimListener(proc.domain)
        listener.check_alone()
        listener.wait_status("idle", 30.0)
        since = walk(listener, 6, 0.40, 1.0)
        listener.wait_status("walking", 60.0)
        listener.wait_for(lambda: tilt_of(listener, since)[1][-1:].max(initial=0.0) > 3.0, 60.0, "the fall begun")
        reply = listener.trigger("/walking_controller/stop")
        assert reply.success, reply.message
        assert "re-planned" not in reply.message and "then at rest" not in reply.message, reply.message
        assert "too late, the robot is falling" in reply.message or "not walking" in reply.message, reply.message
        listener.wait_status("fallen", 60.0)
        refused = listener.trigger("/walking_controller/start")
        assert not refused.success and "fallen" in refused.message

        listener.wait_for(lambda: tilt_of(listener, since)[1][-1] > 45.0, 30.0, "the IMU lying down")
        stamps, tilt = tilt_of(listener, since)
        start = int(np.argmax(tilt > 3.0))
        assert tilt[start] > 3.0
        past = np.nonzero(tilt > 45.0)[0]
        assert len(past) and (stamps[past[0]] - stamps[start]) / 1e9 < 2.0
        assert listener.trigger("/walking_controller/reset").success
        listener.wait_status("idle", 10.0)
    finally:
        if listener is not None:
            listener.close()
        assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())


def test_small_robot_walks_a_footstep_path(tmp_path, ros_env):
    config = sim_config(tmp_path, base="sim-small", rates=RATES)
    proc = start_sim(config, ros_env, speed=SPEED)
    listener = None
    try:
        ready(proc)
        listener = SimListener(proc.domain)
        listener.check_alone()
        listener.wait_status("idle", 30.0)
        listener.wait_for(lambda: listener.latest_stamp("/sim/ground_truth/base") > 0, 30.0, "the base")
        start = listener.latest_stamp("/sim/ground_truth/base")
        _, base0 = listener.snapshot("/sim/ground_truth/base", start)
        plan = [("left", 0.11, 0.05), ("right", 0.22, -0.05), ("left", 0.33, 0.05), ("right", 0.44, -0.05)]
        listener.publish_footsteps(plan)
        listener.wait_status("walking", 30.0)
        listener.wait_status("done", 60.0)

        def arrived() -> bool:
            _, b = listener.snapshot("/sim/ground_truth/base", start)
            return b[-1, 0] > 0.3 and not np.any(b[-1, 7:13])
        listener.wait_for(arrived, 60.0, "the robot held still at the end of the path")
        held = listener.latest_stamp("/sim/ground_truth/base")
        listener.wait_for(lambda: min(listener.latest_stamp(t) for t in ("/left_ankle_ft", "/right_ankle_ft"))
                          >= held, 30.0, "both wrenches up to the base's last stamp")  # topics arrive apart
        ls, left = listener.snapshot("/left_ankle_ft", start)
        rs, right = listener.snapshot("/right_ankle_ft", start)
        n = min(len(ls), len(rs))
        assert touch_downs(left[:, 2]) == 2 and touch_downs(right[:, 2]) == 2
        _, base = listener.snapshot("/sim/ground_truth/base", start)
        assert base[-1, 0] - base0[0, 0] == pytest.approx((0.33 + 0.44) / 2, abs=0.01)
        weight = 30.0 * 9.81
        assert np.mean(left[n - 20:n, 2] + right[n - 20:n, 2]) == pytest.approx(weight, rel=0.02)
    finally:
        if listener is not None:
            listener.close()
        assert proc.stop(STOP_GRACE_S) == 0, "\n".join(proc.lines())
