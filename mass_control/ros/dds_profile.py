"""The package's Fast DDS profile, loaded by every mass_control process before rclpy starts.

Fast DDS reads the XML file named by ``FASTRTPS_DEFAULT_PROFILES_FILE`` (Fast DDS 2.x, the
version of Jazzy) or ``FASTDDS_DEFAULT_PROFILES_FILE`` (3.x) when the process creates its
first participant. Unless the user named one, :func:`use_package_profile` names
``config/dds/fastdds_profile.xml`` in both (reliable writers' heartbeat every 100 ms; why:
that file). Other RMW implementations ignore them.
"""

from __future__ import annotations

import os
from pathlib import Path

from mass_sim.config_files import config_directory
from mass_sim.validation import ConfigurationError

PROFILE_VARIABLES = ("FASTDDS_DEFAULT_PROFILES_FILE", "FASTRTPS_DEFAULT_PROFILES_FILE")
PROFILE_NAME = "fastdds_profile.xml"


def package_profile() -> Path | None:
    """The package's profile file, or None when the config directory does not have it."""
    try:
        path = config_directory() / "dds" / PROFILE_NAME
    except ConfigurationError:
        return None
    return path if path.is_file() else None


def use_package_profile() -> Path | None:
    """Point Fast DDS at the package's profile unless a profile is already named; returns
    the profile in effect that this function chose (None: the user's, or none found)."""
    if any(os.environ.get(name) for name in PROFILE_VARIABLES):
        return None
    path = package_profile()
    if path is not None:
        for name in PROFILE_VARIABLES:
            os.environ[name] = str(path)
    return path
