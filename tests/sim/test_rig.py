"""The hand rig and `MujocoBackend` on the probe scene (a table and a wall): each mode, the
sensor's sign, fixed fingers realised by the palm, task-frame holding, faults, noise, trace."""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from primdsl.backend import HAND, AxisCommand, Backend, BackendFault, ramp
from primdsl.sim.backend import MujocoBackend, _arrival
from primdsl.sim.scene import SimFinger, SimHand
from primdsl.sim.scenes.probe import ProbeScene

pytestmark = pytest.mark.sim

WALL_X = 0.10


def hand(fixed_f1: bool = True, capsule: bool = False) -> SimHand:
    f1 = SimFinger("f1", "thumb", () if fixed_f1 else ("x", "y", "z"), (0.0, 0.0, -0.05),
                   tip_size=(0.008,))
    f2 = SimFinger("f2", "index", ("x", "y", "z"), (-0.03, 0.0, -0.05), friction=0.3,
                   **({"tip": "capsule", "tip_size": (0.004, 0.01), "tip_axis": "x"} if capsule
                      else {"tip_size": (0.004,)}))
    spare = SimFinger("spare", "ring", ("x", "y", "z"), (0.03, 0.0, -0.05), used=False)
    return SimHand("test", (f1, f2, spare))


def backend(h: SimHand | None = None, **kw) -> MujocoBackend:
    kw.setdefault("seed", 0)
    b = MujocoBackend(ProbeScene(wall_x=WALL_X), h or hand(), **kw)
    b.start()
    return b


def cmd(b, f, axis, mode, **kw) -> None:
    b.command(f, axis, AxisCommand(mode, **kw))


def target(b, i: int) -> float:
    """The p/i target of channel i: the rig's position actuator's activation."""
    return float(b._target_mv[i])


def run(b, seconds: float) -> None:
    for _ in range(int(round(seconds / b.control_period))):
        b.step()


def test_is_a_backend_and_offers_used_fingers():
    b = backend()
    assert isinstance(b, Backend)
    infos = {f.name: f for f in b.fingers()}
    assert set(infos) == {"f1", "f2", HAND}  # the unused finger is not offered
    assert infos["f1"].axes == ("x", "y", "z")  # a fixed finger moves with the arm
    assert not infos[HAND].force_sensing
    assert np.allclose(b.position("f1"), (0.0, 0.0, 0.05))  # palm (0, 0, 0.1) + home
    assert np.allclose(b.position(HAND), (0.0, 0.0, 0.10))


def test_force_sensor_reads_the_applied_force_with_its_sign():
    """f2 pushes down with 2 N: it reads (0, 0, -2), and the table receives exactly that."""
    b = backend()
    cmd(b, "f2", "z", "f", force=-2.0)
    run(b, 0.5)
    fx, fy, fz = b.force("f2")
    assert fz == pytest.approx(-2.0, abs=0.02) and abs(fx) < 0.02 and abs(fy) < 0.02
    m, d = b.model, b.data
    table, total, f6 = m.geom("table").id, np.zeros(3), np.zeros(6)
    for i in range(d.ncon):  # force the table receives, world frame
        c = d.contact[i]
        if table in (c.geom1, c.geom2):
            mujoco.mj_contactForce(m, d, i, f6)
            f = c.frame.reshape(3, 3).T @ f6[:3]  # force of geom1 on geom2
            total += f if c.geom2 == table else -f
    assert np.allclose(total, b.force("f2"), atol=1e-6)


def test_p_mode_holds_a_target():
    b = backend()
    for a, v in zip("xyz", (-0.02, 0.01, 0.03)):
        cmd(b, "f2", a, "p", position=v)
    run(b, 0.4)
    assert np.allclose(b.position("f2"), (-0.02, 0.01, 0.03), atol=3e-4)


def test_f_mode_applies_the_commanded_force_against_the_wall():
    b = backend()
    cmd(b, "f2", "x", "f", force=1.5)
    run(b, 0.8)
    assert b.force("f2")[0] == pytest.approx(1.5, abs=0.03)
    assert b.position("f2")[0] == pytest.approx(WALL_X - 0.004, abs=5e-4)  # tip radius 4 mm


def test_i_mode_complies_around_its_target():
    """Impedance K 100 N/m, reference 0.5 N: free, it settles at x_d + F/K; against the wall
    with x_d 10 mm behind the face it pushes 0.5 + 100 * 0.01 = 1.5 N."""
    b = backend()
    cmd(b, "f2", "x", "i", position=0.0, stiffness=100.0, damping=20.0, force=0.5)
    run(b, 1.5)
    assert b.position("f2")[0] == pytest.approx(0.005, abs=3e-4)
    x_face = WALL_X - 0.004
    cmd(b, "f2", "x", "i", position=x_face + 0.01, stiffness=100.0, damping=20.0, force=0.5)
    run(b, 2.0)
    assert b.force("f2")[0] == pytest.approx(1.5, abs=0.05)


def test_fixed_finger_is_realised_by_the_palm():
    b = backend()
    palm0 = np.array(b.position(HAND))
    cmd(b, "f1", "x", "p", position=0.03)
    run(b, 0.4)
    assert b.position("f1")[0] == pytest.approx(0.03, abs=3e-4)
    assert b.position(HAND)[0] - palm0[0] == pytest.approx(0.03, abs=3e-4)


def test_fixed_finger_force_is_its_own_contact_force_whatever_the_others_push():
    """f1 (fixed) presses the table with 1.5 N while f2 presses with 2 N: the palm's force
    controller takes up f2's reaction, so each reads what it was commanded."""
    b = backend()
    cmd(b, "f2", "z", "f", force=-2.0)
    cmd(b, "f1", "z", "f", force=-1.5)
    run(b, 1.5)
    assert b.force("f1")[2] == pytest.approx(-1.5, abs=0.05)
    assert b.force("f2")[2] == pytest.approx(-2.0, abs=0.05)


def test_fixed_finger_wins_over_hand():
    b = backend()
    cmd(b, "f1", "z", "p", position=0.04)
    cmd(b, HAND, "z", "p", position=0.2)  # ignored: f1 owns the palm's z
    run(b, 0.4)
    assert b.position("f1")[2] == pytest.approx(0.04, abs=3e-4)
    assert b.overridden["z"] == 1


def test_moving_finger_holds_its_task_position_while_the_palm_moves():
    b = backend(hand(fixed_f1=False))
    p2 = np.array(b.position("f2"))
    for a, v in zip("xyz", p2):
        cmd(b, "f2", a, "p", position=float(v))
    n = 500
    for k in range(1, n + 1):  # palm +30 mm in x and +20 mm in z in 0.5 s
        last = k == n  # then hold: a velocity without a goal would move on
        cmd(b, HAND, "x", "p", position=0.03 * k / n, velocity=0.0 if last else 0.06)
        cmd(b, HAND, "z", "p", position=0.10 + 0.02 * k / n, velocity=0.0 if last else 0.04)
        b.step()
        assert np.linalg.norm(np.array(b.position("f2")) - p2) < 1e-3
    run(b, 0.2)
    assert np.allclose(b.position(HAND), (0.03, 0.0, 0.12), atol=3e-4)
    assert np.allclose(b.position("f2"), p2, atol=3e-4)
    cmd(b, "f2", "x", "p", position=float(p2[0]) + 0.01)  # and moves when its target moves
    run(b, 0.3)
    assert b.position("f2")[0] == pytest.approx(p2[0] + 0.01, abs=3e-4)


def test_unoffered_axes_are_ignored_and_held():
    h = SimHand("planar", (SimFinger("f1", "a", (), (0.0, 0.0, -0.05)),
                           SimFinger("f2", "b", ("x", "z"), (-0.03, 0.0, -0.05))))
    b = backend(h)
    cmd(b, "f2", "y", "p", position=0.05)
    run(b, 0.2)
    assert b.ignored == {"f2.y": 1}
    assert abs(b.position("f2")[1]) < 1e-4
    with pytest.raises(ValueError):
        cmd(b, "f9", "x", "p", position=0.0)


def test_capsule_tip_along_x():
    b = backend(hand(capsule=True))
    g = b.model.geom("tip_f2").id
    axis = b.data.geom_xmat[g].reshape(3, 3)[:, 2]  # a capsule's long axis is its local z
    assert abs(axis[0]) == pytest.approx(1.0, abs=1e-9)
    cmd(b, "f2", "z", "f", force=-1.0)
    run(b, 0.5)
    assert b.force("f2")[2] == pytest.approx(-1.0, abs=0.03)
    assert b.position("f2")[2] == pytest.approx(0.004, abs=3e-4)  # lies on the table


def test_noise_is_seeded_and_of_the_given_size():
    reads = []
    for seed in (7, 7, 8):
        b = backend(seed=seed, noise=0.01)
        samples = []
        for _ in range(400):
            b.step()
            samples.append(b.force("f2"))
        reads.append(np.array(samples))
    assert np.array_equal(reads[0], reads[1]) and not np.array_equal(reads[0], reads[2])
    assert np.std(reads[0]) == pytest.approx(0.01, rel=0.15)
    b = backend(seed=1, noise=0.01)
    b.step()
    assert b.force("f2") == b.force("f2")  # one draw per step


def test_fingers_without_force_sensing_read_zero():
    h = SimHand("blind", (SimFinger("f1", "a", ("x", "y", "z"), (0.0, 0.0, -0.05),
                                    force_sensing=False),))
    b = backend(h)
    cmd(b, "f1", "z", "f", force=-1.0)
    run(b, 0.3)
    assert b.force("f1") == (0.0, 0.0, 0.0) and b.force(HAND) == (0.0, 0.0, 0.0)
    assert b.position("f1")[2] == pytest.approx(0.006, abs=3e-4)  # it does press the table
    assert not {f.name: f for f in b.fingers()}["f1"].force_sensing


def test_blow_up_raises_backend_fault():
    b = backend()
    b.data.qvel[:] = np.nan  # MuJoCo resets a NaN state (and warns)
    with pytest.raises(BackendFault) as err:
        for _ in range(b._check_every):
            b.step()
    assert err.value.kind == "simulation_unstable"
    b = backend(speed_check_every=1)
    b.data.qvel[b.model.joint("tip_f2_x").dofadr[0]] = 500.0  # finite but absurd
    with pytest.raises(BackendFault) as err:
        b.step()
    assert err.value.kind == "simulation_unstable"


def test_a_reset_the_warnings_do_not_show_is_found_from_the_clock():
    """With one physics step a period the backend sums MuJoCo's clock itself (the time
    property costs more than the rest of a period's bookkeeping); a state reset that sets
    the clock back is found at the next speed check, within `speed_check_every` periods."""
    b = backend()
    run(b, 0.05)
    assert b.time() == b.data.time == b._last_time  # the same sum, bit for bit
    mujoco.mj_resetData(b.model, b.data)  # the clock back to 0, no warning
    with pytest.raises(BackendFault) as err:
        for _ in range(b._check_every):
            b.step()
    assert err.value.kind == "simulation_unstable" and "reset the simulation between" in str(err.value)


def test_trace_hook_records_each_tick():
    rows: list[dict] = []
    b = backend(trace=rows.append)
    b.enter_state("A.1")
    cmd(b, "f2", "z", "f", force=-1.0)
    run(b, 0.01)
    assert len(rows) == 10 and rows[-1]["state"] == "A.1"
    assert rows[-1]["f2"]["m"] == "ppf" and rows[-1]["f1"]["m"] == "ppp"
    assert math.isclose(rows[-1]["t"], 0.01, abs_tol=1e-9)
    assert set(rows[-1]) == {"t", "state", "f1", "f2"}


def test_a_ramp_command_moves_its_target_to_the_goal_and_holds_there():
    """One command with a velocity and a goal: the backend moves the target itself (in the
    period after the command by one step), stops at the goal, and drops the feed-forward."""
    b = backend(noise=0.0)
    z0 = b.position("f2")[2]
    goal = z0 + 0.004
    cmd(b, "f2", "z", "p", position=z0, velocity=0.02, goal=goal)  # 4 mm at 20 mm/s: 200 periods
    i = b._route[("f2", "z")][0]
    targets = []
    for _ in range(300):
        targets.append(target(b, i))  # the target the period's physics step runs with
        b.step()
    steps = np.diff(targets)
    assert steps[:150] == pytest.approx(0.02 * b.control_period, abs=1e-12)  # on its own
    assert max(targets) == targets[-1] == goal - b._route[("f2", "z")][1]  # stopped at the goal
    assert targets[-1] - targets[0] == pytest.approx(0.004, abs=1e-9)
    assert float(b._ctrl_mot[i]) == 0.0  # the velocity feed-forward ends with the ramp
    assert float(b._ctrl_pos[i]) == 0.0 and i not in b._moving  # and so does the target's velocity
    run(b, 0.3)
    assert b.position("f2")[2] == pytest.approx(goal, abs=2e-4)  # the tip got there


RAMPS = [(0.02, 0.004), (-0.02, -0.004), (0.013, 0.0031), (0.05, 1e-6), (0.001, 0.0007), (-0.04, 0.0)]


@pytest.mark.parametrize("speed, distance", RAMPS)
def test_mujoco_moves_a_ramp_as_ramp_defines_it(speed, distance):
    """A control period of one physics step: MuJoCo moves the target (the activation, its
    velocity in ctrl, the goal its range). Period by period it is ``ramp(start, velocity *
    period, k, goal)`` to rounding (MuJoCo sums the steps where `ramp` multiplies), the
    feed-forward ends in the period `ramp` arrives in, and the target is then the goal
    exactly: goals on a step and off one."""
    b = backend(noise=0.0)
    assert b._int
    z0 = b.position("f2")[2]
    i, base = b._route[("f2", "z")]
    cmd(b, "f2", "z", "p", position=z0, velocity=speed, goal=z0 + distance)
    dx = speed * b.control_period
    ff = float(b._ctrl_mot[i])
    assert ff == b._kv0[i] * speed and float(b._ctrl_pos[i]) == speed
    goal = z0 + distance - base
    arrive = _arrival(z0 - base, dx, goal)
    for k in range(int(abs(distance / dx)) + 5):
        want = ramp(z0 - base, dx, k, goal)
        b.step()  # period k; the events of period k come first
        assert float(b._ctrl_mot[i]) == (ff if k < arrive else 0.0), k  # what period k ran with
        if k >= arrive:
            assert float(b._ctrl_pos[i]) == 0.0 and target(b, i) == goal == want, k  # held at the goal
        else:  # after period k's step: the target of period k + 1
            assert target(b, i) == pytest.approx(ramp(z0 - base, dx, k + 1, goal), rel=0, abs=1e-15), k
    assert i not in b._ramps and i not in b._moving  # arrived: nothing moves it any more


@pytest.mark.parametrize("speed, distance", RAMPS)
def test_a_ramp_of_several_physics_steps_a_period_moves_as_ramp_defines_it_bit_for_bit(speed, distance):
    """A control period of two physics steps: the backend moves the target a period at a
    time (MuJoCo would move it within the period), ``ramp(start, velocity * period, k,
    goal)`` exactly (the arrival period found once, when it first moves)."""
    b = backend(noise=0.0, control_period=0.002)
    assert not b._int and b._nsub == 2
    z0 = b.position("f2")[2]
    i, base = b._route[("f2", "z")]
    cmd(b, "f2", "z", "p", position=z0, velocity=speed, goal=z0 + distance)
    dx = speed * b.control_period
    for k in range(int(abs(distance / dx)) + 5):
        b.step()
        assert target(b, i) == ramp(z0 - base, dx, k, z0 + distance - base), k
        assert float(b._ctrl_pos[i]) == 0.0  # MuJoCo does not move it
    assert i not in b._ramps  # arrived: nothing moves it any more


def test_the_arrival_period_is_the_first_in_which_ramp_gives_the_goal():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        x, dx = float(rng.uniform(-0.1, 0.1)), float(rng.choice([-1, 1]) * 10 ** rng.uniform(-8, -3))
        goal = x + dx * float(rng.choice([rng.uniform(0, 300), int(rng.integers(0, 300)), -3.0]))
        k = _arrival(x, dx, goal)
        assert ramp(x, dx, k, goal) == goal
        assert k == 1 or ramp(x, dx, k - 1, goal) != goal
    assert _arrival(0.0, 1e-5, None) == math.inf


def test_a_dither_moves_the_target_up_and_down_around_the_setpoint():
    b = backend(noise=0.0)
    z0 = b.position("f2")[2]
    cmd(b, "f2", "z", "p", position=z0, dither=0.002, dither_frequency=5.0, dither_phase=math.pi / 2)
    i = b._route[("f2", "z")][0]
    base = target(b, i) - 0.002  # sent at the crest: sin(pi / 2) = 1
    targets = []
    for _ in range(400):
        b.step()
        targets.append(target(b, i) - base)
    t = np.arange(400) * b.control_period  # after the k-th step: the target of period k - 1
    assert targets == pytest.approx(0.002 * np.cos(2 * math.pi * 5.0 * t), abs=1e-12)
    cmd(b, "f2", "z", "p", position=z0)  # a command without one stops it
    run(b, 0.05)
    assert target(b, i) == pytest.approx(base) and float(b._ctrl_pos[i]) == 0.0


@pytest.mark.parametrize("period", [0.001, 0.002])
@pytest.mark.parametrize("mode", ["p", "i"])
def test_a_resend_is_the_last_command_from_another_position_bit_for_bit(mode, period):
    """`resend` (a ramp held back a period) leaves the backend as the full command
    `AxisCommand.at(position)` does: target, controls, gains, goal range and the ramp's
    periods after it, while the ramp moves and once it has arrived; MuJoCo moving it (one
    physics step a period) or the backend (two)."""
    kw = {"force": 0.3, "stiffness": 200.0, "damping": 5.0} if mode == "i" else {}
    fast, full = backend(noise=0.0, control_period=period), backend(noise=0.0, control_period=period)
    z0 = fast.position("f2")[2]
    i = fast._route[("f2", "z")][0]
    first = AxisCommand(mode, position=z0, velocity=0.02, goal=z0 + 0.001, **kw)  # 50 periods
    for b in (fast, full):
        b.command("f2", "z", first)
    x = z0
    for k in range(120):
        if k % 3 == 1:  # held back: the same command from where the target stands
            x = target(fast, i) + fast._route[("f2", "z")][1]
            fast.resend("f2", "z", x)
            full.command("f2", "z", first.at(x))
        for b in (fast, full):
            b.step()
        assert target(fast, i) == target(full, i), k
        assert np.array_equal(fast.data.ctrl, full.data.ctrl), k
        assert np.array_equal(fast.model.actuator_gainprm, full.model.actuator_gainprm)
        assert np.array_equal(fast.model.actuator_biasprm, full.model.actuator_biasprm)
        assert np.array_equal(fast.model.actuator_actrange, full.model.actuator_actrange)
        assert (i in fast._ramps) == (i in full._ramps) and fast._moving == full._moving, k
    assert i not in fast._ramps and i not in fast._moving  # arrived
    assert float(fast._ctrl_mot[i]) == pytest.approx(0.3 if mode == "i" else 0.0)


def test_a_resend_on_a_backend_with_its_own_apply_is_the_full_command():
    """A subclass that does more per command (the articulated hands' gains follow the
    fingers' effective mass) is given the full command, never the in-place restart."""
    class Counting(MujocoBackend):
        applied: list = []

        def _apply(self, i, cmd, base):
            self.applied.append((i, cmd.position))
            super()._apply(i, cmd, base)

    b = Counting(ProbeScene(wall_x=WALL_X), hand(), seed=0, noise=0.0)
    b.start()
    z0 = b.position("f2")[2]
    b.command("f2", "z", AxisCommand("p", position=z0, velocity=0.02, goal=z0 + 0.001))
    b.step()
    b.applied.clear()
    b.resend("f2", "z", z0 + 1e-5)
    assert b.applied == [(b._route[("f2", "z")][0], z0 + 1e-5)]
