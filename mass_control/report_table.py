"""A readable text table of a comparison document (one row per law)."""

from __future__ import annotations

from mass_control.metrics import BODY_AXES, EARTH_AXES


def format_metric(value: float | None, digits: int, width: int = 0) -> str:
    """A metric value with ``digits`` decimals, or ``n/a`` for None (e.g. a run < 10 s)."""
    return ("n/a" if value is None else f"{value:.{digits}f}").rjust(width)


def _triple(block: dict, axes: tuple[str, ...], width: int = 8, digits: int = 3) -> str:
    return " ".join(format_metric(block[axis], digits, width) for axis in axes)


def comparison_table(document: dict) -> str:
    """Eq. 32 effort (earth and body), RMS error after 10 s and max |U| per law."""
    header = (f"preset {document['preset']}: {document['duration_s']:g} s at dt = "
              f"{document['dt_s'] * 1e3:g} ms")
    columns = (f"{'law':<8} {'status':<16} | {'Eq.32 earth x / y / psi':^26} | "
               f"{'Eq.32 body surge / sway / yaw':^26} | {'RMS e after 10 s':^26} | "
               f"{'max |U| x / y / psi':^26}")
    lines = [header, columns, "-" * len(columns)]
    for run in document["runs"]:
        if not run["bounded"]:
            lines.append(f"{run['law']:<8} {'DIVERGED':<16} | at t = {run['diverged_at_s']:.3f} s:"
                         f" {run['divergence_reason']}")
            continue
        lines.append(
            f"{run['law']:<8} {'bounded':<16} | {_triple(run['effort_eq32'], EARTH_AXES)} | "
            f"{_triple(run['effort_eq32_body'], BODY_AXES)} | "
            f"{_triple(run['rms_error_after_10s'], EARTH_AXES, digits=4)} | "
            f"{_triple(run['max_abs_u'], EARTH_AXES, digits=1)}"
        )
    return "\n".join(lines)
