"""A recorded run: one rosbag2 bag turned into the :class:`RunSeries` of its closed loop.

How a bag becomes a run (docs/ros-interfaces.md, docs/nodes.md):

- samples: the ``odom`` stamps that have a ``wrench`` with the same stamp, in stamp order
  (a repeated stamp counts once, its first message); when the bag holds
  ``plant/ground_truth`` (a plant with noisy sensors publishes it), the tracking is
  measured on the truth instead: every truth stamp, with the newest wrench stamped at or
  before it (the command the plant held, as when the sensors lost that sample; zero before
  the first answer, as during a sensor latency), and ``measured_on`` says which was used
  (``truth`` or ``odom``);
- time axis: t = 0 at the plant's first step (the ``first_step_stamp_ns`` of the plant's
  ``/diagnostics`` where recorded, else the first sample's stamp), in both modes, so that a
  realtime bag stamped with wall time gives the same metrics as a lockstep one;
- eta, eta_dot [m, m, rad; m/s, m/s, rad/s]: ``measurement_from_odometry``, yaw unwrapped
  against the previous sample; U = J(psi) tau [N, N, N m] from the body wrench;
- eta_d, eta_d_dot: the recorded ``reference`` horizons evaluated at each stamp, from the
  newest horizon (by header stamp) that covers it; samples no horizon covers are left out
  (and reported);
- ``controller/sliding_surface``, ``controller/gains/k1``, ``k2``, ``controller/tde_estimate``
  and ``plant/disturbance`` matched by stamp: a missing topic gives zeros (s, k1, k2) or None
  (TDE estimate, disturbance); a sample missing on a present topic gives NaN;
- law: the value ``law`` of the controller's ``/diagnostics`` status, else the bag's name;
  preset: the caller's, else ``custom_data`` ``preset``/``scenario`` of metadata.yaml; the
  divergence limits are that scenario's when it names one, else the defaults; a divergence
  the plant reported on ``/diagnostics`` (``diverged_at_s``) counts when it comes first.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mass_control.analysis.divergence import DivergenceLimits
from mass_control.analysis.run_outcome import RunOutcome
from mass_control.analysis.series import RunSeries
from mass_control.bag.reader import BagError, BagReader
from mass_control.controller.heading import HeadingContinuity
from mass_control.messages.convert import ns_from_time, odometry_sample, reference_points
from mass_control.reference.horizon import ReferenceHorizon
from mass_control.scenario import load_scenario, scenario_names
from mass_sim.measurement import command_from_body_wrench
from mass_sim.timing import NANOSECONDS

ODOM, WRENCH, REFERENCE = "odom", "wrench", "reference"
SLIDING, K1, K2, TDE = ("controller/sliding_surface", "controller/gains/k1",
                        "controller/gains/k2", "controller/tde_estimate")
DISTURBANCE, DIAGNOSTICS, TRUTH = "plant/disturbance", "diagnostics", "plant/ground_truth"
VECTOR3 = "geometry_msgs/msg/Vector3Stamped"
WRENCH_TYPE = "geometry_msgs/msg/WrenchStamped"
TOPIC_TYPES = {
    ODOM: "nav_msgs/msg/Odometry",
    TRUTH: "nav_msgs/msg/Odometry",
    WRENCH: WRENCH_TYPE,
    REFERENCE: "trajectory_msgs/msg/MultiDOFJointTrajectory",
    SLIDING: VECTOR3, K1: VECTOR3, K2: VECTOR3, TDE: VECTOR3,
    DISTURBANCE: WRENCH_TYPE,
    DIAGNOSTICS: "diagnostic_msgs/msg/DiagnosticArray",
}
REQUIRED_TOPICS = (ODOM, WRENCH, REFERENCE)
DEFAULT_PRESET = "bag"


class MissingTopicsError(BagError):
    """A bag lacks topics the evaluation needs (exit code 1)."""


@dataclass(kw_only=True)
class BagRun(RunOutcome):
    """One bag turned into a run: its outcome and what the comparison document needs."""

    bag: Path
    preset: str | None
    stamps_ns: np.ndarray
    measured_on: str = "odom"
    notes: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        """The bag's name: a bare file's stem, or its directory's name."""
        return _bag_name(self.bag)


def _vector(message: object) -> tuple[float, float, float]:
    vector = message.vector
    return (float(vector.x), float(vector.y), float(vector.z))


def _wrench(message: object) -> tuple[float, float, float]:
    wrench = message.wrench
    return (float(wrench.force.x), float(wrench.force.y), float(wrench.torque.z))


def _read_diagnostics(message: object, recorded: _Recorded) -> None:
    """What the run needs of a DiagnosticArray: the controller's ``law``; the plant's
    ``first_step_stamp_ns`` and, after a divergence, ``diverged_at_s`` and its reason."""
    for status in message.status:
        values = {pair.key: pair.value for pair in status.values}
        if values.get("law") and (recorded.law is None or "controller" in status.name):
            recorded.law = values["law"]
        if "plant" not in status.name:
            continue
        if values.get("first_step_stamp_ns", "").isdigit():
            recorded.first_step_ns = int(values["first_step_stamp_ns"])
        if values.get("diverged_at_s") not in (None, "", "None"):
            recorded.plant_divergence = (float(values["diverged_at_s"]),
                                         values.get("divergence_reason", "diverged"))


def _check_topics(bag: BagReader, notes: list[str]) -> dict[str, str]:
    """{our topic name: the bag's} for the usable topics present.

    Raises BagError for a required topic of the wrong type, MissingTopicsError for required
    topics that are absent or empty; an optional topic of the wrong type is left out, with a
    note in ``notes``.
    """
    present: dict[str, str] = {}
    wrong, missing = [], []
    for name, msgtype in TOPIC_TYPES.items():
        summary = bag.find_topic(name)
        if summary is None:
            if name in REQUIRED_TOPICS:
                missing.append(name)
        elif summary.msgtype != msgtype:
            problem = f"{summary.name!r} is {summary.msgtype}, expected {msgtype}"
            if name in REQUIRED_TOPICS:
                wrong.append(problem)
            else:
                notes.append(f"topic {problem}: ignored")
        elif summary.count == 0 and name in REQUIRED_TOPICS:
            missing.append(f"{name} (no messages)")
        else:
            present[name] = summary.name
    if wrong:
        raise BagError(f"{bag.path}: wrong topic type: {'; '.join(wrong)}")
    if missing:
        raise MissingTopicsError(
            f"{bag.path}: missing required topic(s): {', '.join(missing)} (the bag has: "
            f"{', '.join(sorted(bag.topics)) or 'no topics'})")
    return present


def _bag_name(path: Path) -> str:
    """A bare ``.mcap`` file's stem, or the bag directory's name."""
    return path.stem if path.is_file() else path.resolve().name


def _select_horizon(horizons: list[ReferenceHorizon], firsts: list[int], start: int,
                    stamp_ns: int) -> tuple[ReferenceHorizon | None, int]:
    """The newest horizon starting at or before ``stamp_ns`` that covers it (and the index
    to start the next, later, search from)."""
    index = start
    while index + 1 < len(firsts) and firsts[index + 1] <= stamp_ns:
        index += 1
    for candidate in range(index, -1, -1):
        horizon = horizons[candidate]
        if horizon.first_ns <= stamp_ns <= horizon.last_ns:
            return horizon, index
    return None, index


@dataclass
class _Recorded:
    """The messages of one bag that the series needs, keyed by header stamp [ns]."""

    odometry: dict[int, tuple[object, int]] = field(default_factory=dict)  # (sample, log ns)
    truth: dict[int, tuple[object, int]] = field(default_factory=dict)  # the same, true state
    wrenches: dict[int, tuple[float, float, float]] = field(default_factory=dict)
    debug: dict[str, dict[int, tuple[float, float, float]]] = field(
        default_factory=lambda: {SLIDING: {}, K1: {}, K2: {}, TDE: {}, DISTURBANCE: {}})
    horizons: dict[int, ReferenceHorizon] = field(default_factory=dict)  # by first point
    law: str | None = None
    first_step_ns: int | None = None  # the plant's first step, t = 0 of the run
    plant_divergence: tuple[float, str] | None = None  # (t [s], reason) the plant reported
    custom_data: dict[str, str] = field(default_factory=dict)


def _collect(path: Path, notes: list[str]) -> _Recorded:
    """One pass over the bag's topics; a repeated stamp keeps its first message."""
    recorded = _Recorded()
    duplicates = bad_references = 0
    with BagReader(path) as bag:
        notes.extend(bag.notes)
        present = _check_topics(bag, notes)
        recorded.custom_data = bag.custom_data
        by_recorded = {topic: name for name, topic in present.items()}
        for item in bag.messages(present.values()):
            name, message = by_recorded[item.topic], item.message
            if name == DIAGNOSTICS:
                _read_diagnostics(message, recorded)
                continue
            if name == REFERENCE:
                try:
                    horizon = ReferenceHorizon(reference_points(message))
                except ValueError:
                    bad_references += 1
                    continue
                recorded.horizons[horizon.first_ns] = horizon  # a later one replaces it
                continue
            stamp_ns = ns_from_time(message.header.stamp)
            if name in (ODOM, TRUTH):
                samples = recorded.odometry if name == ODOM else recorded.truth
                if stamp_ns in samples:
                    duplicates += name == ODOM
                    continue
                samples[stamp_ns] = (odometry_sample(message), item.log_time_ns)
            elif name == WRENCH:
                recorded.wrenches.setdefault(stamp_ns, _wrench(message))
            elif name == DISTURBANCE:
                recorded.debug[name].setdefault(stamp_ns, _wrench(message))
            else:
                recorded.debug[name].setdefault(stamp_ns, _vector(message))
    if duplicates:
        notes.append(f"{duplicates} repeated odometry stamps counted once")
    if bad_references:
        notes.append(f"{bad_references} reference messages without pose, velocity and "
                     "acceleration ignored")
    return recorded


def read_bag_run(path: Path | str, preset: str | None = None) -> BagRun:
    """The run recorded in one bag (see the module docstring); raises BagError."""
    path = Path(path)
    notes: list[str] = []
    recorded = _collect(path, notes)
    odometry, wrenches = recorded.odometry, recorded.wrenches
    custom = recorded.custom_data
    preset = preset or custom.get("preset") or custom.get("scenario") or None
    law = recorded.law or _bag_name(path)
    matched = sorted(set(odometry) & set(wrenches))
    if len(odometry) > len(matched):
        notes.append(f"{len(odometry) - len(matched)} odometry samples without a wrench of "
                     "the same stamp left out")
    if not matched:
        raise BagError(f"{path}: no odometry stamp has a wrench with the same stamp "
                       f"({len(odometry)} odometry, {len(wrenches)} wrench messages)")
    measured_on = "odom"
    if recorded.truth:
        measured_on, odometry = "truth", recorded.truth
        matched, wrenches = _held_wrenches(sorted(recorded.truth), wrenches)
    firsts = sorted(recorded.horizons)
    horizons = [recorded.horizons[first] for first in firsts]
    columns: dict[str, list] = {key: [] for key in ("stamp", "eta", "eta_dot", "eta_d",
                                                    "eta_d_dot", "u")}
    heading, search_from, uncovered = HeadingContinuity(), 0, 0
    for stamp_ns in matched:
        horizon, search_from = _select_horizon(horizons, firsts, search_from, stamp_ns)
        reference = None if horizon is None else horizon.sample(stamp_ns)
        if reference is None:
            uncovered += 1
            continue
        x_d, y_d, yaw_d = reference[0]
        eta, eta_dot, psi_d = heading.measure(odometry[stamp_ns][0], yaw_d)
        heading.commit(eta[2], psi_d)
        columns["stamp"].append(stamp_ns)
        columns["eta"].append(eta)
        columns["eta_dot"].append(eta_dot)
        columns["eta_d"].append((x_d, y_d, psi_d))
        columns["eta_d_dot"].append(reference[1])
        columns["u"].append(command_from_body_wrench(eta[2], wrenches[stamp_ns]))
    if uncovered:
        notes.append(f"{uncovered} samples that no recorded reference horizon covers left out")
    if not columns["stamp"]:
        raise BagError(f"{path}: no recorded reference horizon covers any of the "
                       f"{len(matched)} samples")
    stamps = np.array(columns["stamp"], dtype=np.int64)

    def matched_topic(name: str, zeros_if_absent: bool) -> np.ndarray | None:
        values = recorded.debug[name]
        if not values:
            return np.zeros((len(stamps), 3)) if zeros_if_absent else None
        missing = [stamp for stamp in columns["stamp"] if stamp not in values]
        if missing:
            notes.append(f"{len(missing)} samples without {name} (NaN there)")
        nan3 = (np.nan, np.nan, np.nan)
        return np.array([values.get(stamp, nan3) for stamp in columns["stamp"]], dtype=float)

    series = RunSeries(
        t_s=(stamps - (stamps[0] if recorded.first_step_ns is None
                       else recorded.first_step_ns)) / NANOSECONDS,
        eta=np.array(columns["eta"], dtype=float),
        eta_dot=np.array(columns["eta_dot"], dtype=float),
        eta_d=np.array(columns["eta_d"], dtype=float),
        eta_d_dot=np.array(columns["eta_d_dot"], dtype=float),
        u_earth=np.array(columns["u"], dtype=float),
        sliding_surface=matched_topic(SLIDING, True),
        k1=matched_topic(K1, True), k2=matched_topic(K2, True),
        tde_estimate=matched_topic(TDE, False),
        disturbance_earth=matched_topic(DISTURBANCE, False),
    )
    log_times = [odometry[stamp][1] for stamp in columns["stamp"]]
    run = BagRun(bag=path, law=law, preset=preset, series=series, stamps_ns=stamps,
                 wall_s=(max(log_times) - min(log_times)) / NANOSECONDS,
                 measured_on=measured_on, notes=notes)
    _detect_divergence(run, _limits(preset), recorded.plant_divergence)
    return run


def _held_wrenches(stamps: list[int], wrenches: dict[int, tuple[float, float, float]],
                   ) -> tuple[list[int], dict[int, tuple[float, float, float]]]:
    """``stamps`` (the truth's), each with the newest wrench stamped at or before it: the
    command the plant held over that step (zero before the first)."""
    answered = sorted(wrenches)
    held: dict[int, tuple[float, float, float]] = {}
    command, index = (0.0, 0.0, 0.0), 0
    for stamp in stamps:
        while index < len(answered) and answered[index] <= stamp:
            command = wrenches[answered[index]]
            index += 1
        held[stamp] = command
    return stamps, held


def _limits(preset: str | None) -> DivergenceLimits:
    """The scenario's divergence limits when ``preset`` names a shipped scenario or a file."""
    if preset is not None and (preset in scenario_names() or Path(preset).is_file()):
        return load_scenario(preset).limits
    return DivergenceLimits()


def _detect_divergence(run: BagRun, limits: DivergenceLimits,
                       reported: tuple[float, str] | None) -> None:
    """The first recorded sample out of ``limits``, or the plant's own report if earlier
    (its last state may not have been published: a non-finite one never is)."""
    series = run.series
    error = series.tracking_error()
    index = limits.first_violation_index(error, series.eta_dot, series.u_earth)
    if index is not None:
        found = (float(series.t_s[index]), limits.violation(
            tuple(error[index]), tuple(series.eta_dot[index]), tuple(series.u_earth[index])))
        reported = found if reported is None or found[0] <= reported[0] else reported
    if reported is not None:
        run.diverged_at_s, run.divergence_reason = reported


