"""Where the package's YAML files live: the source tree, a colcon install, or the ament index.

Files are found by kind and name, e.g. ``config_file('scenarios', 'paper')`` is
``<config>/scenarios/paper.yaml``; a name that is a path to an existing file is used as is.
``MASS_CONTROL_CONFIG_DIR`` overrides the search.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from mass_sim.validation import ConfigurationError

PACKAGE = "mass_control"


def _candidates() -> list[Path]:
    here = Path(__file__).resolve()
    found = []
    if os.environ.get("MASS_CONTROL_CONFIG_DIR"):
        found.append(Path(os.environ["MASS_CONTROL_CONFIG_DIR"]))
    found.append(here.parents[1] / "config")  # source tree: <repo>/config
    # colcon install: <prefix>/lib/pythonX.Y/site-packages/mass_sim/config_files.py
    if len(here.parents) > 4:
        found.append(here.parents[4] / "share" / PACKAGE / "config")
    try:
        from ament_index_python.packages import get_package_share_directory
        found.append(Path(get_package_share_directory(PACKAGE)) / "config")
    except (ImportError, LookupError, OSError):  # no ament index, or it does not know us
        pass
    return found


def config_directory() -> Path:
    """The first existing configuration directory among the candidates."""
    for candidate in _candidates():
        if candidate.is_dir():
            return candidate
    raise ConfigurationError(
        "cannot find the mass_control config directory; set MASS_CONTROL_CONFIG_DIR"
    )


def available(kind: str) -> list[str]:
    """Names of the YAML files of ``kind`` (e.g. 'scenarios'), sorted."""
    return sorted(path.stem for path in (config_directory() / kind).glob("*.yaml"))


def config_file(kind: str, name: str) -> Path:
    """The YAML file for ``name`` of ``kind``, or ``name`` itself if it is an existing file."""
    as_path = Path(name)
    if as_path.suffix in (".yaml", ".yml") and as_path.is_file():
        return as_path
    path = config_directory() / kind / f"{name}.yaml"
    if not path.is_file():
        raise ConfigurationError(
            f"unknown {kind[:-1]} {name!r}: no file {path}; available: {available(kind)}"
        )
    return path


# libyaml's parser under PyYAML's safe constructor and resolver (the same values as
# yaml.safe_load, about ten times faster: a campaign loads three files per case).
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml_mapping(path: Path) -> Mapping[str, Any]:
    """A YAML file that must hold a mapping; a clear error otherwise."""
    try:
        with open(path, encoding="utf-8") as stream:
            data = yaml.load(stream, Loader=SAFE_LOADER)
    except (OSError, yaml.YAMLError) as error:
        raise ConfigurationError(f"cannot read {path}: {error}") from None
    if not isinstance(data, Mapping):
        raise ConfigurationError(f"{path}: expected a YAML mapping at the top level")
    return data
