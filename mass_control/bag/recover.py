"""Rebuild a readable bag from a directory whose writer was killed (SIGKILL, power loss).

A killed :class:`~mass_control.bag.writer.BagWriter` (or rosbag2) leaves ``<name>_0.mcap``
without summary and footer, possibly ending in a half-written chunk, and no
``metadata.yaml``. :func:`recover` reads the file front to back with the MCAP stream reader,
keeps every complete record (a chunk counts only if it is complete and its CRC matches),
stops at the first truncated or damaged one, and writes a complete bag in the same directory:

- the file as found is renamed ``<file>.mcap.damaged`` and kept (delete it by hand once the
  rebuilt bag is checked); ``metadata.yaml`` does not list it, so readers ignore it;
- ``<name>_0.mcap`` is rewritten with the same schemas, channels (QoS, type hash) and
  messages (log/publish times and bytes unchanged), with chunk indexes and statistics, in the
  chunk compression of the original unless ``--compression`` says otherwise;
- ``metadata.yaml`` (version 9) is written atomically; ``custom_data`` and ``ros_distro``
  come from the last ``rosbag2`` metadata record found in the file.

A recovery that was itself interrupted is resumed from the ``.damaged`` file. A bag that is
already complete (``metadata.yaml`` present and the file has its summary) is left alone.

Command line: ``python -m mass_control.bag.recover DIR [--compression keep|zstd|lz4|none]``.
Exit codes: 0 recovered (or nothing to do), 2 usage error (DIR missing or not a directory),
3 nothing recoverable (no .mcap file, not an MCAP file, or not one complete message).
"""

from __future__ import annotations

import argparse
import struct
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.exceptions import EndOfFile, McapError
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader, breakup_chunk

from mass_control.bag.writer import COMPRESSIONS, BagWriter, bag_file_name, parse_qos_profiles

EXIT_OK = 0
EXIT_USAGE = 2
EXIT_NOTHING_TO_RECOVER = 3
DAMAGED_SUFFIX = ".damaged"
# What a truncated or damaged tail raises from the MCAP reader (struct.error for a short
# field, EndOfFile for a short record, CRC and decompression errors for a bad chunk, ...).
_READ_ERRORS = (McapError, struct.error, EOFError, ValueError, KeyError, OSError,
                MemoryError, UnicodeDecodeError, IndexError, RuntimeError)


class RecoveryError(Exception):
    """Recovery refused or impossible; ``exit_code`` is what the command line returns."""

    def __init__(self, message: str, exit_code: int) -> None:
        super().__init__(message)
        self.exit_code = exit_code


@dataclass
class RecoveryReport:
    """What :func:`recover` found and wrote."""

    directory: Path
    source: Path
    damaged: Path | None = None
    rebuilt: Path | None = None
    messages: int = 0
    topics: dict[str, int] = field(default_factory=dict)
    chunks: int = 0
    bytes_total: int = 0
    bytes_kept: int = 0
    tail_error: str = ""
    already_complete: bool = False

    def line(self) -> str:
        """One line for the user."""
        if self.already_complete:
            return f"{self.directory}: bag is complete, nothing to recover"
        lost = self.bytes_total - self.bytes_kept
        tail = f"; dropped {lost} bytes at the end ({self.tail_error})" if lost else ""
        return (f"{self.directory}: recovered {self.messages} messages on {len(self.topics)} "
                f"topics from {self.chunks} complete chunks{tail}; the file as found is kept "
                f"as {self.damaged.name if self.damaged else '-'}")


def _is_complete(path: Path) -> bool:
    """True when the MCAP file has its footer and summary statistics."""
    try:
        with open(path, "rb") as stream:
            summary = make_reader(stream).get_summary()
        return summary is not None and summary.statistics is not None
    except _READ_ERRORS:
        return False


def find_source(directory: Path) -> tuple[Path, Path]:
    """(file to read, original name to restore) in a bag directory; RecoveryError if none."""
    if not directory.exists():
        raise RecoveryError(f"{directory}: no such directory", EXIT_USAGE)
    if not directory.is_dir():
        raise RecoveryError(f"{directory}: not a directory (give the bag directory)",
                            EXIT_USAGE)
    damaged = sorted(directory.glob(f"*.mcap{DAMAGED_SUFFIX}"))
    if damaged:  # an earlier recovery was interrupted: start again from what was found
        original = damaged[0].with_name(damaged[0].name[:-len(DAMAGED_SUFFIX)])
        return damaged[0], original
    expected = directory / bag_file_name(directory)
    candidates = [expected] if expected.is_file() else sorted(directory.glob("*.mcap"))
    if not candidates:
        content = "empty" if not any(directory.iterdir()) else "has no .mcap file"
        raise RecoveryError(f"{directory}: nothing to recover (the directory is {content})",
                            EXIT_NOTHING_TO_RECOVER)
    if len(candidates) > 1:
        raise RecoveryError(f"{directory}: several .mcap files {[p.name for p in candidates]}"
                            f"; split bags are not supported", EXIT_USAGE)
    return candidates[0], candidates[0]


def _top_level_records(path: Path, report: RecoveryReport) -> Iterator[Any]:
    """Complete top-level records; stops at (and notes) the first truncated or bad one."""
    with open(path, "rb") as stream:
        reader = StreamReader(stream, skip_magic=False, emit_chunks=True, validate_crcs=False)
        records = reader.records
        while True:
            try:
                record = next(records)
            except StopIteration:
                report.bytes_kept = report.bytes_total
                return
            except _READ_ERRORS as error:
                report.tail_error = _describe(error)
                return
            if isinstance(record, Chunk):
                try:
                    inner = breakup_chunk(record, validate_crc=True)
                except _READ_ERRORS as error:
                    report.tail_error = f"damaged chunk: {_describe(error)}"
                    return
                report.chunks += 1
                report.bytes_kept = stream.tell()
                yield record.compression, inner
            else:
                report.bytes_kept = stream.tell()
                yield None, [record]
            if isinstance(record, Footer):
                report.bytes_kept = report.bytes_total
                return


def _describe(error: BaseException) -> str:
    """A short reason for where reading stopped."""
    if isinstance(error, (EndOfFile, struct.error, EOFError)):
        return "truncated record"
    return f"{type(error).__name__}: {error}"[:200]


def _first_compression(path: Path) -> str:
    """Chunk compression of the first complete chunk ('none' when there is none)."""
    scratch = RecoveryReport(path.parent, path)
    for compression, _ in _top_level_records(path, scratch):
        if compression is not None:
            return compression or "none"
    return "none"


def _bag_metadata(records: list[Metadata]) -> dict[str, Any]:
    """The last ``rosbag2`` metadata record's mapping ({} when none is readable)."""
    for record in reversed(records):
        try:
            data = yaml.safe_load(record.metadata.get("serialized_metadata", "")) or {}
        except yaml.YAMLError:
            continue
        if isinstance(data, dict):
            return data
    return {}


def recover(directory: Path | str, compression: str = "keep") -> RecoveryReport:
    """Rebuild the bag in ``directory`` (see the module docstring); returns the report."""
    directory = Path(directory)
    source, original = find_source(directory)
    metadata_path = directory / "metadata.yaml"
    rebuilt = directory / bag_file_name(directory)
    report = RecoveryReport(directory, source, bytes_total=source.stat().st_size)
    if metadata_path.exists() and rebuilt.is_file() and _is_complete(rebuilt):
        report.already_complete = True
        return report
    if compression != "keep" and compression not in COMPRESSIONS:
        raise RecoveryError(f"compression must be keep or one of {sorted(COMPRESSIONS)}",
                            EXIT_USAGE)
    try:
        with open(source, "rb") as stream:
            if stream.read(8) != b"\x89MCAP0\r\n":
                raise RecoveryError(f"{source}: not an MCAP file", EXIT_NOTHING_TO_RECOVER)
    except OSError as error:
        raise RecoveryError(f"{source}: {error}", EXIT_NOTHING_TO_RECOVER) from None
    chosen = _first_compression(source) if compression == "keep" else compression
    chosen = chosen if chosen in COMPRESSIONS else "zstd"

    # Read everything first that decides what the bag contains (cheap: no message bytes kept).
    metadata_records: list[Metadata] = []
    message_total = 0
    for _, records in _top_level_records(source, RecoveryReport(directory, source)):
        for record in records:
            if isinstance(record, Metadata) and record.name == "rosbag2":
                metadata_records.append(record)
            elif isinstance(record, Message):
                message_total += 1
    if message_total == 0:
        raise RecoveryError(f"{source}: no complete message to recover (the recording was "
                            f"killed before its first flush?)", EXIT_NOTHING_TO_RECOVER)
    previous = _bag_metadata(metadata_records)

    if source == original:
        damaged = source.with_name(source.name + DAMAGED_SUFFIX)
        source.rename(damaged)
        source = damaged
    else:
        damaged = source
    report.source, report.damaged = source, damaged
    rebuilt.unlink(missing_ok=True)  # a rebuild that was interrupted
    metadata_path.unlink(missing_ok=True)
    writer = BagWriter(directory, compression=chosen, exist_ok=True,
                       custom_data=previous.get("custom_data") or None,
                       ros_distro=str(previous.get("ros_distro") or "jazzy"))
    schemas: dict[int, Schema] = {}
    channels: dict[int, int] = {}  # channel id in the source -> in the rebuilt file
    topics: dict[int, str] = {}
    try:
        for _, records in _top_level_records(source, report):
            for record in records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel) and record.id not in channels:
                    schema = schemas.get(record.schema_id)
                    if schema is None or not schema.name:
                        continue  # no type: rosbag2 cannot describe such a topic
                    channels[record.id] = writer.add_topic(
                        record.topic, schema.name,
                        parse_qos_profiles(record.metadata.get("offered_qos_profiles", "")),
                        record.metadata.get("topic_type_hash", ""),
                        schema=(schema.encoding, schema.data.decode("utf-8")))
                    topics[record.id] = record.topic
                elif isinstance(record, Message) and record.channel_id in channels:
                    writer.write(channels[record.channel_id], record.data, record.log_time,
                                 record.publish_time, record.sequence)
                    topic = topics[record.channel_id]
                    report.topics[topic] = report.topics.get(topic, 0) + 1
                    report.messages += 1
    finally:
        writer.close()
    report.rebuilt = rebuilt
    return report


def main(argv: list[str] | None = None) -> int:
    """``python -m mass_control.bag.recover DIR``: rebuild a killed recording in place."""
    parser = argparse.ArgumentParser(
        prog="python -m mass_control.bag.recover",
        description="Rebuild a readable rosbag2 bag (MCAP) from a directory whose writer was "
                    "killed. The file as found is kept as <file>.mcap.damaged. Exit codes: 0 "
                    "recovered or already complete, 2 usage error, 3 nothing recoverable.")
    parser.add_argument("directory", type=Path, help="the bag directory")
    parser.add_argument("--compression", default="keep",
                        choices=["keep", *sorted(COMPRESSIONS)],
                        help="chunk compression of the rebuilt file (default: as found)")
    arguments = parser.parse_args(argv)
    try:
        report = recover(arguments.directory, arguments.compression)
    except RecoveryError as error:
        print(f"recover: error: {error}", file=sys.stderr)
        return error.exit_code
    print(report.line())
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
