"""The safety contract in the pure core: output limits, odometry checks, fault and recovery."""

import dataclasses
import math

import numpy as np
import pytest

from mass_control.controller.core import ControllerCore
from mass_control.controller.guard import FAULT, OK, WAITING, OdometryGuard
from mass_control.controller.heading import HeadingContinuity, continued_noisy_pose
from mass_control.controller.limits import DEFAULT_LIMITS, CommandLimiter, CommandLimits, LimitedLaw
from mass_control.reference.horizon import ReferenceHorizon, horizon_points
from mass_control.scenario import load_scenario
from mass_control.simulate import simulate_law
from mass_sim.measurement import (
    OdometrySample,
    body_wrench_from_command,
    command_from_body_wrench,
    measurement_from_odometry,
    noisy_fields,
    odometry_from_state,
)
from mass_sim.validation import ConfigurationError

MS = 1_000_000
FRAMES = ("world_ned", "base_link_frd")
TIMEOUT_NS = 200 * MS


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper")


# --- limits ---------------------------------------------------------------------------


def test_saturation_clips_each_axis_and_counts():
    limiter = CommandLimiter(CommandLimits((10.0, 20.0, 5.0)))
    assert limiter.apply(0, (15.0, -25.0, 1.0)) == (10.0, -20.0, 1.0)
    assert limiter.apply(MS, (1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)
    assert limiter.saturated_samples == 1


def test_rate_limit_ramps_from_zero_with_the_real_interval():
    limiter = CommandLimiter(CommandLimits((100.0, 100.0, 100.0), max_rate=(10.0, 0.0, 0.0)))
    assert limiter.apply(0, (50.0, 50.0, 0.0)) == (0.0, 50.0, 0.0)  # first sample: from zero
    assert limiter.apply(100 * MS, (50.0, 50.0, 0.0)) == pytest.approx((1.0, 50.0, 0.0))
    assert limiter.apply(400 * MS, (50.0, 50.0, 0.0)) == pytest.approx((4.0, 50.0, 0.0))
    assert limiter.apply(500 * MS, (-50.0, 0.0, 0.0)) == pytest.approx((3.0, 0.0, 0.0))
    limiter.reset()
    assert limiter.apply(600 * MS, (50.0, 50.0, 0.0))[0] == 0.0


@pytest.mark.parametrize(("limits", "message"), [
    ({"max_abs": (0.0, 1.0, 1.0)}, "max_abs"),
    ({"max_abs": (1.0, math.inf, 1.0)}, "max_abs"),
    ({"max_abs": (1.0, 1.0, 1.0), "max_rate": (-1.0, 0.0, 0.0)}, "max_rate"),
])
def test_bad_limits_are_refused(limits, message):
    with pytest.raises(ConfigurationError, match=message):
        CommandLimits(**limits)


def test_default_limits_never_act_in_the_paper_scenario(paper):
    """So the paper's numbers are the unlimited law's (docs/reliability.md)."""
    for law in ("cst", "st_tde", "ast_tde"):
        run = simulate_law(paper, law, duration_s=100.0)
        tau = [body_wrench_from_command(eta[2], u)
               for eta, u in zip(run.series.eta.tolist(), run.series.u_earth.tolist())]
        peak = [max(abs(t[i]) for t in tau) for i in range(3)]
        assert all(p < 0.7 * m for p, m in zip(peak, DEFAULT_LIMITS.max_abs)), (law, peak)


@pytest.mark.parametrize("law", ("st_tde", "ast_tde"))
def test_saturation_respected_and_tde_told_the_applied_command(paper, law):
    """A 30 m, 1 rad initial error under 100 N / 10 N m limits: every wrench within them, the
    TDE estimate still equal to the true perturbation (it is built on the applied command;
    built on the unlimited one it is off by 1e4 N and the ship misses the track), and the
    ship on the reference after 60 s."""
    limits = CommandLimits((100.0, 100.0, 10.0))
    scenario = dataclasses.replace(paper, command_limits=limits, plant=dataclasses.replace(
        paper.plant, initial_state=(30.0, -30.0, 1.0, 0.0, 0.0, 0.0)))
    series = simulate_law(scenario, law, duration_s=60.0).series
    tau = np.asarray([body_wrench_from_command(eta[2], u)
                      for eta, u in zip(series.eta.tolist(), series.u_earth.tolist())])
    assert (np.abs(tau) <= np.asarray(limits.max_abs) * (1 + 1e-12)).all()
    assert (np.abs(tau) >= np.asarray(limits.max_abs) * (1 - 1e-12)).any(axis=0).all()
    estimate_error = np.abs(series.tde_estimate[1:] - series.perturbation_true[:-1]).max()
    assert estimate_error < 0.01
    final_error = np.abs(series.eta[-1] - series.eta_d[-1])
    assert (final_error < [0.5, 0.5, 0.05]).all(), final_error


def test_limited_law_reports_the_applied_command_to_the_tde(paper):
    """Ship held still (acc_hat = 0, N = 0): the next TDE estimate is exactly U_{k-1}, which
    must be the saturated command J(psi) tau_applied, not what the law asked for."""
    law = paper.make_law("st_tde")
    limited = LimitedLaw(law, CommandLimits((0.01, 0.01, 0.001)))
    eta, still = (5.0, 5.0, 0.3), (0.0, 0.0, 0.0)
    reference = paper.trajectory.sample(0.0)
    first = limited.step(0, eta, still, reference)
    assert [abs(t) for t in first] == [0.01, 0.01, 0.001]
    limited.step(MS, eta, still, reference)
    assert law.tde_estimate == pytest.approx(command_from_body_wrench(0.3, first), abs=1e-15)


# --- the guard ------------------------------------------------------------------------


def sample(x=1.0, **fields):
    values = {"x": x, "y": 2.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0, "u": 0.5,
              "v": 0.0, "r": 0.0}
    values.update(fields)
    return OdometrySample(**values)


def test_guard_walks_waiting_ok_fault_ok():
    guard = OdometryGuard(*FRAMES, TIMEOUT_NS)
    assert guard.state == WAITING
    assert guard.check(0, *FRAMES, sample()) is None and guard.accept(0, 0) is True
    assert guard.state == OK
    assert guard.check(10 * MS, *FRAMES, sample()) is None
    assert guard.accept(10 * MS, 10 * MS) is False
    reason = guard.check(20 * MS, *FRAMES, sample(u=math.nan))
    assert guard.state == FAULT and reason.startswith("non_finite") and "u" in reason
    assert guard.check(30 * MS, *FRAMES, sample()) is None
    assert guard.accept(30 * MS, 30 * MS) is True and guard.recoveries == 1


@pytest.mark.parametrize("field", ["x", "y", "qx", "qy", "qz", "qw", "u", "v", "r"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_every_non_finite_field_is_a_named_fault(field, bad):
    guard = OdometryGuard(*FRAMES, TIMEOUT_NS)
    reason = guard.check(0, *FRAMES, sample(**{field: bad}))
    assert reason == f"non_finite: non-finite {field}" and guard.faults["non_finite"] == 1


def test_stamps_must_advance_and_frames_must_match():
    guard = OdometryGuard(*FRAMES, TIMEOUT_NS)
    guard.accept(50 * MS, 0)
    assert guard.check(50 * MS, *FRAMES, sample()).startswith("stamp_backwards")
    assert guard.check(40 * MS, *FRAMES, sample()).startswith("stamp_backwards")
    assert guard.check(60 * MS, "map", "base_link", sample()).startswith("wrong_frame")
    assert guard.faults["stamp_backwards"] == 2 and guard.faults["wrong_frame"] == 1


def test_timeout_is_on_the_controller_clock_and_forgets_the_stamp():
    guard = OdometryGuard(*FRAMES, TIMEOUT_NS)
    guard.accept(10**18, 0)  # a source on another clock
    assert guard.poll(TIMEOUT_NS) is False
    assert guard.poll(TIMEOUT_NS + 1) is True and guard.reason.startswith("odometry_timeout")
    assert guard.poll(10 * TIMEOUT_NS) is True and guard.faults["odometry_timeout"] == 1
    assert guard.check(0, *FRAMES, sample()) is None  # a restarted source, clock at 0 again
    assert guard.accept(0, 11 * TIMEOUT_NS) is True and guard.state == OK


def test_a_gap_in_the_stamps_restarts_the_law():
    guard = OdometryGuard(*FRAMES, TIMEOUT_NS)
    guard.accept(0, 0)
    assert guard.accept(TIMEOUT_NS, 1) is False
    assert guard.accept(2 * TIMEOUT_NS + 1, 2) is True and guard.gaps == 1


# --- the core -------------------------------------------------------------------------


def core_for(paper, law="ast_tde", limits=DEFAULT_LIMITS):
    core = ControllerCore(paper.make_law(law), limits, OdometryGuard(*FRAMES, TIMEOUT_NS))
    core.horizon = ReferenceHorizon(horizon_points(paper.trajectory, 0, 100 * MS, 200))
    return core


def states(paper, law, seconds=3.0):
    run = simulate_law(paper, law, duration_s=seconds)
    return [tuple(eta) + tuple(eta_dot)
            for eta, eta_dot in zip(run.series.eta.tolist(), run.series.eta_dot.tolist())]


@pytest.mark.parametrize("law", ("cst", "st_tde", "ast_tde"))
def test_core_gives_the_offline_wrench_and_recovers_without_a_jump(paper, law):
    """Offline states in, 1 kHz: the core's wrench is the law's; a NaN burst is answered with
    zero; the first wrench after it is what a freshly started law gives for that sample."""
    core, trajectory = core_for(paper, law), paper.trajectory
    recorded = states(paper, law)
    for k in range(1000):
        answer = core.on_odometry(k * MS, *FRAMES, odometry_from_state(recorded[k]), k * MS)
        assert answer.fault is None and all(math.isfinite(t) for t in answer.tau_body)
    for k in range(1000, 1050):
        answer = core.on_odometry(k * MS, *FRAMES, sample(x=math.nan), k * MS)
        assert answer.tau_body == (0.0, 0.0, 0.0) and answer.fault.startswith("non_finite")
    answer = core.on_odometry(1050 * MS, *FRAMES, odometry_from_state(recorded[1050]),
                              1050 * MS)
    fresh = paper.make_law(law)
    eta, eta_dot = measurement_from_odometry(odometry_from_state(recorded[1050]), None)
    expected = body_wrench_from_command(eta[2], fresh.step(1050 * MS, eta, eta_dot,
                                                           trajectory.sample(1.05)))
    assert answer.fault is None and answer.tau_body == pytest.approx(expected, rel=1e-9)
    assert core.guard.recoveries == 1


def test_core_waits_for_a_reference_then_faults_when_it_runs_out(paper):
    core = core_for(paper)
    horizon, core.horizon = core.horizon, None
    assert core.on_odometry(0, *FRAMES, sample(), 0) is None  # start-up: nothing to answer
    assert core.guard.state == WAITING and core.no_reference == 1
    core.horizon = horizon
    assert core.on_odometry(MS, *FRAMES, sample(), MS).fault is None
    late = core.on_odometry(10**12, *FRAMES, sample(), 2 * MS)
    assert late.tau_body == (0.0, 0.0, 0.0) and late.fault.startswith("no_reference")


@pytest.mark.parametrize("law", ("st_tde", "ast_tde"))
def test_a_repeated_first_sample_is_answered_again_without_a_law_step(paper, law):
    """A lockstep plant publishes sample 0 again until it is answered: each repeat gets the
    first answer again, no fault, and the law's history is the one of a single sample 0, so
    every later wrench is that of a run without the repeats. A sample with the same stamp
    but other values is still a stamp that does not advance."""
    recorded = states(paper, law, seconds=0.1)
    once, repeated = core_for(paper, law), core_for(paper, law)
    first = once.on_odometry(0, *FRAMES, odometry_from_state(recorded[0]), 0)
    for repeat in range(3):
        again = repeated.on_odometry(0, *FRAMES, odometry_from_state(recorded[0]), repeat * MS)
        assert again == first
    assert repeated.repeats == 2 and repeated.guard.state == OK
    for k in range(1, 50):
        a = once.on_odometry(k * MS, *FRAMES, odometry_from_state(recorded[k]), k * MS)
        b = repeated.on_odometry(k * MS, *FRAMES, odometry_from_state(recorded[k]), k * MS)
        assert a == b and a.fault is None
    assert repeated.guard.faults["stamp_backwards"] == 0 and repeated.guard.recoveries == 0
    moved = odometry_from_state((recorded[49][0] + 0.01, *recorded[49][1:]))
    other = repeated.on_odometry(49 * MS, *FRAMES, moved, 50 * MS)
    assert other.fault.startswith("stamp_backwards") and other.tau_body == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("law", ("cst", "st_tde", "ast_tde"))
def test_a_start_3_5_rad_off_the_reference_heading_turns_the_short_way_as_offline(paper, law):
    """The yaw of odometry is only known to whole turns: at the first sample the core takes
    the turn nearest the reference (e_psi = 3.5 - 2 pi), and the offline loop does the same
    with the plant's own yaw, so both give the same wrenches."""
    start = dataclasses.replace(paper.plant, initial_state=(0.0, 0.0, 3.5, 0.0, 0.0, 0.0))
    scenario = dataclasses.replace(paper, plant=start)
    offline = simulate_law(scenario, law, duration_s=1.0)
    assert offline.series.tracking_error()[0, 2] == pytest.approx(3.5 - 2 * math.pi)
    core = core_for(scenario, law)
    plant_state = (0.0, 0.0, 3.5, 0.0, 0.0, 0.0)  # as the plant has it, not the turned copy
    answer = core.on_odometry(0, *FRAMES, odometry_from_state(plant_state), 0)
    expected = body_wrench_from_command(3.5, tuple(offline.series.u_earth[0]))
    assert answer.tau_body == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert core.law.sliding_surface[2] == pytest.approx(offline.series.sliding_surface[0, 2])


# --- the applied command ------------------------------------------------------------------


def _still_core(paper):
    """ST-TDE behind the core, the ship held still at one pose (acc_hat = 0, N = 0: the next
    TDE estimate is exactly the U_{k-1} the law believes was applied)."""
    core = core_for(paper, "st_tde")
    still = odometry_from_state((5.0, 5.0, 0.3, 0.0, 0.0, 0.0))
    return core, still


def test_a_report_of_another_applied_wrench_becomes_the_tdes_previous_command(paper):
    """The plant held an older wrench (a late answer): the estimate at the next sample is
    built on that wrench, J(psi) tau_held, not on the one the controller sent."""
    core, still = _still_core(paper)
    sent = core.on_odometry(0, *FRAMES, still, 0).tau_body
    held = (0.5, -0.25, 0.125)
    core.on_applied(MS, held)
    core.on_odometry(MS, *FRAMES, still, MS)
    assert core.law.tde_estimate == pytest.approx(command_from_body_wrench(0.3, held),
                                                  abs=1e-12)
    assert core.applied_corrections == 1
    assert sent != held


def test_a_report_of_the_sent_wrench_or_none_changes_nothing(paper):
    """Lockstep: the plant applied what was sent; the law's own U_{k-1} stands to the bit."""
    reported, unreported = _still_core(paper), _still_core(paper)
    first = reported[0].on_odometry(0, *FRAMES, reported[1], 0).tau_body
    unreported[0].on_odometry(0, *FRAMES, unreported[1], 0)
    reported[0].on_applied(MS, first)
    a = reported[0].on_odometry(MS, *FRAMES, reported[1], MS)
    b = unreported[0].on_odometry(MS, *FRAMES, unreported[1], MS)
    assert a.tau_body == b.tau_body
    assert reported[0].applied_corrections == 0


def test_the_offline_loops_compiled_reading_is_the_cores_reading_of_the_message_bit_for_bit():
    """continued_noisy_pose on HeadingContinuity.held_yaws (the offline loop's reading) against
    measure on the OdometrySample the sensor model publishes (the controller core), over
    3000 samples with heading noise wild enough to cross +-pi, desired yaws running over
    several turns and restarts of the law: the same eta, eta_dot and psi_d to the bit, and
    the rule itself: the first yaw after a (re)start lies within pi of the desired yaw."""
    rng = np.random.default_rng(5)
    offline, core = HeadingContinuity(), HeadingContinuity()
    started = True
    for k in range(3000):
        if rng.random() < 0.01:
            offline.restart()
            core.restart()
            started = True
        state = tuple(rng.normal(0.0, [20.0, 20.0, 8.0, 1.0, 1.0, 0.3]).tolist())
        noise = tuple(rng.normal(0.0, [0.5, 0.5, 1.5, 0.05, 0.05, 0.01]).tolist())
        desired = 0.01 * k + float(rng.normal(0.0, 0.5))
        expected = core.measure(OdometrySample(*noisy_fields(state, noise)), desired)
        x, y, psi, x_dot, y_dot, r, psi_d = continued_noisy_pose(
            state, np.asarray([noise]), 0, desired, *offline.held_yaws())
        assert ((x, y, psi), (x_dot, y_dot, r), psi_d) == expected
        eta, _, psi_d = expected
        if started:
            assert abs(eta[2] - psi_d) <= math.pi
            started = False
        offline.commit(eta[2], psi_d)
        core.commit(eta[2], psi_d)
