"""The package's Fast DDS profile for realtime runs: the environment that names it.

Fast DDS reads the XML file named by ``FASTRTPS_DEFAULT_PROFILES_FILE`` (Fast DDS 2.x, the
version of Jazzy) or ``FASTDDS_DEFAULT_PROFILES_FILE`` (3.x) when a process creates its
first participant. ``config/dds/fastdds_profile.xml`` sets the reliable writers' heartbeat to
100 ms (why: that file). ``sil --mode realtime`` starts its processes with
:func:`with_realtime_profile`; started by hand, a realtime plant and controller need the
variable exported (docs/nodes.md). Lockstep runs keep Fast DDS's defaults: they have no
deadline for the profile to help meet (docs/decisions.md). A profile the user already named
is kept. Other RMW implementations ignore the variables.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from mass_sim.config_files import config_directory
from mass_sim.validation import ConfigurationError

PROFILE_VARIABLES = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")
PROFILE_NAME = "fastdds_profile.xml"


def package_profile() -> Path | None:
    """The package's profile file, or None when the config directory does not have it."""
    try:
        path = config_directory() / "dds" / PROFILE_NAME
    except ConfigurationError:
        return None
    return path if path.is_file() else None


def with_realtime_profile(environment: Mapping[str, str]) -> dict[str, str]:
    """``environment`` naming the package's profile in both variables, unless it names a
    profile already (then unchanged)."""
    result = dict(environment)
    path = package_profile()
    if path is not None and not any(result.get(name) for name in PROFILE_VARIABLES):
        result.update(dict.fromkeys(PROFILE_VARIABLES, str(path)))
    return result
