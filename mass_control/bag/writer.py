"""A rosbag2 bag directory writer (MCAP storage) in pure Python: what rosbag2 Jazzy writes.

Layout (docs/ros-interfaces.md, Bags)::

    <dir>/<name>_0.mcap     name = basename of <dir>
    <dir>/metadata.yaml     rosbag2_bagfile_information, version 9

The MCAP file has profile ``ros2``; one schema per type, encoding ``ros2msg`` with the full
definition text (:mod:`mass_control.bag.msg_definitions`); one channel per topic, message
encoding ``cdr``, channel metadata ``offered_qos_profiles`` (the YAML rosbag2 writes, version
9 enum names) and ``topic_type_hash`` (``RIHS01_...``). Messages go into chunks (compression
``zstd`` by default, ``lz4`` or ``none``) with message indexes; the summary holds schemas,
channels, statistics, chunk and metadata indexes. At close a ``rosbag2`` metadata record
carries the same metadata as ``metadata.yaml`` (key ``serialized_metadata``), as the rosbag2
MCAP plugin writes it; a first one, written at open, holds the metadata of the empty bag.

Crash safety: :meth:`BagWriter.flush` closes the current chunk and hands it to the OS, so a
killed process loses only what it wrote after its last flush; such a file has no summary and
no ``metadata.yaml`` until :mod:`mass_control.bag.recover` rebuilds them. :meth:`BagWriter.close`
finishes the file, fsyncs it, and writes ``metadata.yaml`` atomically (temporary file, fsync,
``os.replace``).

Times are integer nanoseconds (log time = receive time, publish time = the sender's stamp).
``compression_format``/``compression_mode`` stay empty, as rosbag2 leaves them for MCAP chunk
compression (they describe rosbag2's own file/message compression, which is not used).
An empty bag gets ``starting_time`` 0 and ``duration`` 0.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from mcap.data_stream import RecordBuilder
from mcap.records import ChunkIndex
from mcap.writer import CompressionType, IndexType, Writer

from mass_control.bag import msg_definitions

COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}
METADATA_VERSION = 9
STORAGE_IDENTIFIER = "mcap"
SERIALIZATION_FORMAT = "cdr"
PROFILE = "ros2"
LIBRARY = "mass_control.bag.writer (mcap-python)"
DEFAULT_CHUNK_SIZE = 768 * 1024  # bytes; the default of the MCAP C++ writer rosbag2 uses
INFINITE_NS = 2**63 - 1  # RMW_DURATION_INFINITE in nanoseconds

# rmw enum values (rmw/types.h) -> the names rosbag2 writes in version 9 metadata.
HISTORY_NAMES = {0: "system_default", 1: "keep_last", 2: "keep_all", 3: "unknown"}
RELIABILITY_NAMES = {0: "system_default", 1: "reliable", 2: "best_effort", 3: "unknown",
                     4: "best_available"}
DURABILITY_NAMES = {0: "system_default", 1: "transient_local", 2: "volatile", 3: "unknown",
                    4: "best_available"}
LIVELINESS_NAMES = {0: "system_default", 1: "automatic", 2: "manual_by_node",
                    3: "manual_by_topic", 4: "unknown", 5: "best_available"}


def rmw_time(nanoseconds: int) -> dict[str, int]:
    """``{sec, nsec}`` as rosbag2 writes an rmw_time_t (infinite: 9223372036 s 854775807 ns)."""
    nanoseconds = min(max(int(nanoseconds), 0), INFINITE_NS)
    return {"sec": nanoseconds // 1_000_000_000, "nsec": nanoseconds % 1_000_000_000}


def qos_profile(*, history: int = 3, depth: int = 0, reliability: int = 1,
                durability: int = 2, deadline_ns: int = INFINITE_NS,
                lifespan_ns: int = INFINITE_NS, liveliness: int = 1,
                liveliness_lease_duration_ns: int = INFINITE_NS,
                avoid_ros_namespace_conventions: bool = False) -> dict[str, Any]:
    """One offered QoS profile as rosbag2 (metadata version 9) records it.

    Enum arguments are rmw values (rclpy's ``QoS*Policy`` ints); durations in nanoseconds.
    The defaults are what Fast DDS reports for a reliable, volatile publisher (history
    unknown, depth 0: a remote endpoint's history is not known).
    """
    return {
        "history": HISTORY_NAMES.get(int(history), "unknown"),
        "depth": int(depth),
        "reliability": RELIABILITY_NAMES.get(int(reliability), "unknown"),
        "durability": DURABILITY_NAMES.get(int(durability), "unknown"),
        "deadline": rmw_time(deadline_ns),
        "lifespan": rmw_time(lifespan_ns),
        "liveliness": LIVELINESS_NAMES.get(int(liveliness), "unknown"),
        "liveliness_lease_duration": rmw_time(liveliness_lease_duration_ns),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


class _Dumper(yaml.SafeDumper):
    """yaml-cpp's layout: sequences indented under their key, ``""`` and ``~`` spelled so."""

    def increase_indent(self, flow: bool = False, indentless: bool = False) -> Any:
        return super().increase_indent(flow, False)


def _represent_str(dumper: yaml.SafeDumper, value: str) -> yaml.Node:
    return dumper.represent_scalar("tag:yaml.org,2002:str", value,
                                   style='"' if value == "" else None)


def _represent_none(dumper: yaml.SafeDumper, value: None) -> yaml.Node:
    return dumper.represent_scalar("tag:yaml.org,2002:null", "~")


_Dumper.add_representer(str, _represent_str)
_Dumper.add_representer(type(None), _represent_none)


def dump_yaml(data: Any) -> str:
    """Block-style YAML in rosbag2's layout (key order kept)."""
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, default_flow_style=False,
                     allow_unicode=True, width=10_000)


def serialize_qos_profiles(profiles: Sequence[Mapping[str, Any]]) -> str:
    """The channel metadata string ``offered_qos_profiles`` (YAML, no trailing newline)."""
    return dump_yaml([dict(p) for p in profiles]).rstrip("\n")


_POLICY_NAMES = {"history": HISTORY_NAMES, "reliability": RELIABILITY_NAMES,
                 "durability": DURABILITY_NAMES, "liveliness": LIVELINESS_NAMES}


def parse_qos_profiles(text: str) -> list[dict[str, Any]]:
    """The profiles of an ``offered_qos_profiles`` string; [] if unreadable.

    Policies written as numbers (metadata version <= 8) are turned into version 9 names.
    """
    try:
        profiles = yaml.safe_load(text) if text else []
    except yaml.YAMLError:
        return []
    if not isinstance(profiles, list):
        return []
    result = []
    for profile in profiles:
        if not isinstance(profile, dict):
            continue
        profile = dict(profile)
        for key, names in _POLICY_NAMES.items():
            value = profile.get(key)
            if isinstance(value, int) and not isinstance(value, bool):
                profile[key] = names.get(value, "unknown")
        result.append(profile)
    return result


@dataclass
class TopicRecord:
    """One topic of the bag: metadata, channel id and the counts so far."""

    name: str
    type: str
    offered_qos_profiles: list[dict[str, Any]]
    type_description_hash: str
    channel_id: int
    serialization_format: str = SERIALIZATION_FORMAT
    message_count: int = 0
    first_ns: int | None = None
    last_ns: int | None = None

    def metadata(self) -> dict[str, Any]:
        """The ``topics_with_message_count`` entry."""
        return {"topic_metadata": {
            "name": self.name, "type": self.type,
            "serialization_format": self.serialization_format,
            "offered_qos_profiles": [dict(p) for p in self.offered_qos_profiles],
            "type_description_hash": self.type_description_hash},
            "message_count": self.message_count}


@dataclass
class _Span:
    """First/last log time and count over all topics."""

    count: int = 0
    first_ns: int | None = None
    last_ns: int | None = None


def bag_file_name(directory: Path) -> str:
    """``<name>_0.mcap`` for a bag directory ``.../<name>``."""
    return f"{Path(directory).resolve().name}_0.mcap"


def fsync_directory(directory: Path) -> None:
    """Make renames/creations in ``directory`` durable (no-op where unsupported)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, fsync it, and rename it over."""
    path = Path(path)
    temporary = path.parent / f".{path.name}.{os.getpid()}.tmp"
    temporary.unlink(missing_ok=True)
    try:
        with open(temporary, "x", encoding="utf-8") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    fsync_directory(path.parent)


class _PackedChunkIndexes:
    """The chunk index records of finished chunks, serialized as the summary will hold them.

    mcap's writer keeps a ChunkIndex object per chunk until it writes the summary, about
    1.3 kB each: at 5 chunks a second (``flush_period`` 0.2 s) a recorder grew by 3.9 MB per
    10 min (``python -m bench.soak --duration 900``). Packed, a chunk costs its record's
    size, about 170 bytes. The writer calls only ``write(builder)`` on the entries of its
    list, which this object answers with the records in order.
    """

    def __init__(self) -> None:
        self.records = bytearray()

    def add(self, index: ChunkIndex) -> None:
        """Append ``index``'s record."""
        builder = RecordBuilder()
        index.write(builder)
        self.records += builder.end()

    def write(self, builder: RecordBuilder) -> None:
        """Write every packed record into the summary being built."""
        builder.write(self.records)


class BagWriter:
    """Write one rosbag2 bag directory; see the module docstring for the format.

    ``directory`` is created (parents too); it must not exist or be empty, unless
    ``exist_ok`` (recovery), which only requires that the .mcap and metadata.yaml do not
    exist. ``chunk_size`` [bytes] bounds a chunk; :meth:`flush` ends one earlier.
    """

    def __init__(self, directory: Path | str, *, compression: str = "zstd",
                 chunk_size: int = DEFAULT_CHUNK_SIZE,
                 custom_data: Mapping[str, str] | None = None, ros_distro: str = "jazzy",
                 exist_ok: bool = False) -> None:
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {sorted(COMPRESSIONS)}, "
                             f"got {compression!r}")
        self.directory = Path(directory)
        if self.directory.exists() and not self.directory.is_dir():
            raise FileExistsError(f"{self.directory} exists and is not a directory")
        if (self.directory.is_dir() and not exist_ok
                and any(self.directory.iterdir())):
            raise FileExistsError(f"bag directory {self.directory} exists and is not empty")
        self.directory.mkdir(parents=True, exist_ok=True)
        self.file_name = bag_file_name(self.directory)
        self.path = self.directory / self.file_name
        self.metadata_path = self.directory / "metadata.yaml"
        for existing in (self.path, self.metadata_path):
            if existing.exists():
                raise FileExistsError(f"{existing} exists; a bag is never overwritten")
        self.compression = compression
        self.custom_data = dict(custom_data) if custom_data else None
        self.ros_distro = ros_distro
        self.topics: dict[str, TopicRecord] = {}
        self._by_channel: dict[int, TopicRecord] = {}
        self._schemas: dict[str, int] = {}
        self._span = _Span()
        self._stream = open(self.path, "xb")  # noqa: SIM115 (closed in close())
        self._mcap = Writer(self._stream, chunk_size=chunk_size,
                            compression=COMPRESSIONS[compression], index_types=IndexType.ALL,
                            repeat_channels=True, repeat_schemas=True, use_chunking=True,
                            use_statistics=True, use_summary_offsets=True, enable_crcs=True,
                            enable_data_crcs=True)
        self._mcap.start(profile=PROFILE, library=LIBRARY)
        self._packed = _PackedChunkIndexes()
        self.closed = False
        # As rosbag2 does at open: a first ``rosbag2`` record, so that custom_data and
        # ros_distro survive a killed writer (the one written at close supersedes it).
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": dump_yaml(self.metadata())})
        self._stream.flush()

    # --- topics ------------------------------------------------------------------------

    def add_topic(self, name: str, type_name: str,
                  offered_qos_profiles: Sequence[Mapping[str, Any]] = (),
                  type_description_hash: str | None = None,
                  schema: tuple[str, str] | None = None) -> int:
        """Register a topic; returns the id to pass to :meth:`write`.

        ``type_name`` is ``pkg/msg/Type``. The schema text is looked up from the installed
        interface files unless ``schema`` = (encoding, text) is given; the type hash likewise
        (empty string when the type has no installed description).
        """
        if self.closed:
            raise ValueError("bag is closed")
        if name in self.topics:
            existing = self.topics[name]
            if existing.type != type_name:
                raise ValueError(f"topic {name} already recorded as {existing.type}, "
                                 f"not {type_name}")
            return existing.channel_id
        if type_description_hash is None:
            try:
                type_description_hash = msg_definitions.type_description_hash(type_name)
            except msg_definitions.DefinitionNotFoundError:
                type_description_hash = ""
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            if schema is None:
                schema = (msg_definitions.SCHEMA_ENCODING,
                          msg_definitions.message_definition(type_name))
            encoding, text = schema
            schema_id = self._mcap.register_schema(type_name, encoding, text.encode("utf-8"))
            self._schemas[type_name] = schema_id
        profiles = [dict(p) for p in offered_qos_profiles]
        channel_id = self._mcap.register_channel(
            name, SERIALIZATION_FORMAT, schema_id,
            {"offered_qos_profiles": serialize_qos_profiles(profiles),
             "topic_type_hash": type_description_hash})
        record = TopicRecord(name, type_name, profiles, type_description_hash, channel_id)
        self.topics[name] = record
        self._by_channel[channel_id] = record
        return channel_id

    # --- messages ----------------------------------------------------------------------

    def write(self, topic_id: int, data: bytes, log_time_ns: int, publish_time_ns: int = 0,
              sequence: int = 0) -> None:
        """Append one serialized (CDR) message; times in nanoseconds."""
        record = self._by_channel[topic_id]
        self._mcap.add_message(topic_id, log_time_ns, data, publish_time_ns,
                               sequence & 0xFFFFFFFF)
        record.message_count += 1
        if record.first_ns is None or log_time_ns < record.first_ns:
            record.first_ns = log_time_ns
        if record.last_ns is None or log_time_ns > record.last_ns:
            record.last_ns = log_time_ns
        span = self._span
        span.count += 1
        if span.first_ns is None or log_time_ns < span.first_ns:
            span.first_ns = log_time_ns
        if span.last_ns is None or log_time_ns > span.last_ns:
            span.last_ns = log_time_ns

    def flush(self, fsync: bool = False) -> None:
        """End the current chunk and hand everything to the OS (``fsync``: to the disk too)."""
        if self.closed:
            return
        self._mcap.flush()
        self._pack_chunk_indexes()
        if fsync:
            os.fsync(self._stream.fileno())

    def _pack_chunk_indexes(self) -> None:
        """Replace the writer's ChunkIndex objects by their records (mcap 1.6's private list,
        the version requirements.txt pins; with another layout nothing is packed)."""
        indexes = getattr(self._mcap, "_Writer__chunk_indices", None)
        if not isinstance(indexes, list):
            return
        first = 1 if indexes and indexes[0] is self._packed else 0
        for index in indexes[first:]:
            self._packed.add(index)
        indexes[:] = [self._packed]

    # --- metadata ----------------------------------------------------------------------

    @property
    def message_count(self) -> int:
        """Messages written so far."""
        return self._span.count

    def metadata(self) -> dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping for what was written so far."""
        span = self._span
        start = span.first_ns if span.first_ns is not None else 0
        duration = (span.last_ns - span.first_ns) if span.first_ns is not None else 0
        return {
            "version": METADATA_VERSION,
            "storage_identifier": STORAGE_IDENTIFIER,
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": span.count,
            "topics_with_message_count": [t.metadata() for t in self.topics.values()],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file_name],
            "files": [{"path": self.file_name,
                       "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration},
                       "message_count": span.count}],
            "custom_data": self.custom_data,
            "ros_distro": self.ros_distro,
        }

    def close(self) -> dict[str, Any]:
        """Finish the MCAP file (summary, footer), fsync, write metadata.yaml atomically.

        Returns the metadata written. Closing twice is harmless.
        """
        if self.closed:
            return self.metadata()
        metadata = self.metadata()
        self._mcap.flush()
        self._mcap.add_metadata("rosbag2", {"serialized_metadata": dump_yaml(metadata)})
        self._mcap.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        fsync_directory(self.directory)
        self.closed = True
        write_text_atomically(self.metadata_path,
                              dump_yaml({"rosbag2_bagfile_information": metadata}))
        return metadata

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()
