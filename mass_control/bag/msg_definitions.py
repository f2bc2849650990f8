"""Schema text and type hash of a ROS 2 message type, from the installed interface files.

rosbag2 stores, for every MCAP schema, the full ``ros2msg`` text: the type's own ``.msg``
file, then each dependency once, depth first, in sorted order, each preceded by a line of 80
``=`` and a line ``MSG: <pkg>/<Type>`` (the name as the referencing file writes it). The
``RIHS01_`` type hash is the one rosidl generated into ``share/<pkg>/msg/<Type>.json``.

Files are looked up under ``<prefix>/share/<pkg>/msg/`` for every prefix on
``AMENT_PREFIX_PATH`` and then ``sys.prefix`` (where the PyPI message wheels install them).
Pure Python: no rclpy, no ROS environment needed.
"""

from __future__ import annotations

import json
import os
import re
import sys
from functools import cache
from pathlib import Path

SEPARATOR = "=" * 80
SCHEMA_ENCODING = "ros2msg"
PRIMITIVE_TYPES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
})
_TYPE_NAME = re.compile(r"^([A-Za-z0-9_]+)/(?:msg/)?([A-Za-z0-9_]+)$")
_FIELD_TYPE = re.compile(r"^([A-Za-z0-9_/]+)(?:\[[^\]]*\])?(?:<=\d+)?\s")


class DefinitionNotFoundError(LookupError):
    """No installed interface file for a type; the message names the type and where we looked."""


def split_type_name(type_name: str) -> tuple[str, str]:
    """``("nav_msgs", "Odometry")`` for ``nav_msgs/msg/Odometry`` or ``nav_msgs/Odometry``."""
    match = _TYPE_NAME.match(type_name)
    if match is None:
        raise DefinitionNotFoundError(f"not a message type name (pkg/msg/Type): {type_name!r}")
    return match[1], match[2]


def full_type_name(type_name: str) -> str:
    """``pkg/msg/Type`` for ``pkg/Type`` or ``pkg/msg/Type``."""
    package, name = split_type_name(type_name)
    return f"{package}/msg/{name}"


def install_prefixes() -> list[Path]:
    """Prefixes searched for ``share/<pkg>``: AMENT_PREFIX_PATH in order, then sys.prefix."""
    prefixes = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    for extra in (Path(sys.prefix), Path(sys.base_prefix)):
        if extra not in prefixes:
            prefixes.append(extra)
    return prefixes


def interface_file(type_name: str, suffix: str) -> Path:
    """The installed ``share/<pkg>/msg/<Type><suffix>`` file (suffix ``.msg`` or ``.json``)."""
    package, name = split_type_name(type_name)
    prefixes = install_prefixes()
    for prefix in prefixes:
        candidate = prefix / "share" / package / "msg" / f"{name}{suffix}"
        if candidate.is_file():
            return candidate
    raise DefinitionNotFoundError(
        f"no share/{package}/msg/{name}{suffix} under any of "
        f"{[str(p) for p in prefixes]} (is the {package} package installed?)")


def dependencies(text: str, package: str) -> list[str]:
    """Non-primitive field types of a ``.msg`` text, sorted, as written (``pkg/Type``).

    A type without a package is in ``package``; comments and constants are skipped.
    """
    found = set()
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        match = _FIELD_TYPE.match(stripped + " ")
        if match is None or match[1] in PRIMITIVE_TYPES:
            continue
        name = match[1]
        found.add(name if "/" in name else f"{package}/{name}")
    return sorted(found)


@cache
def _msg_text(type_name: str) -> str:
    return interface_file(type_name, ".msg").read_text(encoding="utf-8")


@cache
def message_definition(type_name: str) -> str:
    """The full ``ros2msg`` schema text of ``type_name``, dependencies included, as rosbag2.

    Raises DefinitionNotFoundError when the type or one of its dependencies is not installed.
    """
    seen: set[str] = set()

    def expand(name: str, depth: int) -> str:
        if depth > 50:
            raise DefinitionNotFoundError(f"recursion too deep resolving {type_name}")
        text = _msg_text(name)
        package, _ = split_type_name(name)
        for dependency in dependencies(text, package):
            if dependency in seen:
                continue
            seen.add(dependency)
            text += f"\n{SEPARATOR}\nMSG: {dependency}\n" + expand(dependency, depth + 1)
        return text

    return expand(type_name, 0)


@cache
def type_description_hash(type_name: str) -> str:
    """The ``RIHS01_<sha256 hex>`` hash of ``type_name`` from its installed type description."""
    path = interface_file(type_name, ".json")
    wanted = full_type_name(type_name)
    try:
        hashes = json.loads(path.read_text(encoding="utf-8"))["type_hashes"]
    except (ValueError, KeyError, TypeError) as error:
        raise DefinitionNotFoundError(f"{path}: no type_hashes ({error})") from None
    for entry in hashes:
        if entry.get("type_name") == wanted:
            return str(entry["hash_string"])
    raise DefinitionNotFoundError(f"{path}: no hash for {wanted}")
