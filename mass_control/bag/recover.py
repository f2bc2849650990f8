"""Rebuild a readable bag from a directory whose recording was killed or damaged.

A killed :class:`~mass_control.bag.writer.BagWriter` (or rosbag2) leaves ``<name>_0.mcap``
without summary and footer, possibly ending in a half-written chunk, and no
``metadata.yaml``; a copied or stored bag may have damaged bytes anywhere, or a broken
``metadata.yaml``. :func:`recover` salvages every intact chunk (docs/bags.md, "recover"):

- the file is walked record by record (:func:`mass_control.bag.mcap_scan.walk`). A chunk is
  kept when its record is complete, it decompresses to its recorded size and its CRC
  matches. After a damaged region (bad record, bad chunk, bytes that are no record) the walk
  searches for the next offset where an intact chunk starts and goes on from there: MCAP
  chunks are compressed and checked independently, so the chunks after a damaged one are
  kept too;
- schemas and channels come from the intact chunks, from records outside them, and from the
  summary section (found from the end of the file through the footer, used only if its CRC
  matches): a message whose chunk is intact is kept even when the chunk that defined its
  channel was lost, as long as the summary is intact;
- what was lost is counted against the summary's statistics and chunk index (if intact),
  else against the old ``metadata.yaml`` (if readable), else it is unknown (a killed
  recording has neither);
- the file as found is renamed ``<file>.mcap.damaged`` and kept (delete it by hand once the
  rebuilt bag is checked); ``metadata.yaml`` does not list it, so readers ignore it;
- ``<name>_0.mcap`` is rewritten with the kept schemas, channels (QoS, type hash) and
  messages (log/publish times and bytes unchanged), with chunk indexes and statistics, in the
  chunk compression of the original unless ``--compression`` says otherwise;
- ``metadata.yaml`` (version 9) is written atomically; ``custom_data`` and ``ros_distro``
  come from the old ``metadata.yaml`` if it was readable, else from the last ``rosbag2``
  metadata record found in the file.

A recovery that was itself interrupted is resumed from the ``.damaged`` file. A bag that
reads without error (:class:`~mass_control.bag.reader.BagReader`: ``metadata.yaml`` and
every byte of the file checked) is left alone.

Command line: ``python -m mass_control.bag.recover DIR [--compression keep|zstd|lz4|none]``.
It prints what it kept and lost, then one line per damaged region. Exit codes: 0 recovered
(or nothing to do), 2 error, one line on stderr (DIR missing or not a directory, no .mcap
file, not an MCAP file, not one intact message).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Message,
    Metadata,
    Schema,
    Statistics,
)

from mass_control.bag import mcap_scan, metadata_file
from mass_control.bag.reader import BagError, BagReader
from mass_control.bag.writer import COMPRESSIONS, BagWriter, bag_file_name, parse_qos_profiles
from mass_sim.interrupt import interruptible

EXIT_OK = 0
EXIT_ERROR = 2
DAMAGED_SUFFIX = ".damaged"
REGIONS_LISTED = 20  # damaged regions printed one per line; the rest are counted


class RecoveryError(Exception):
    """Recovery refused or impossible; ``exit_code`` is what the command line returns."""

    def __init__(self, message: str, exit_code: int = EXIT_ERROR) -> None:
        super().__init__(message)
        self.exit_code = exit_code


@dataclass
class Survey:
    """What one walk over a damaged file found (no message bytes kept)."""

    damage: list[mcap_scan.Damage] = field(default_factory=list)
    sources: list[int] = field(default_factory=list)  # offsets of intact chunks / messages
    chunks: int = 0  # intact chunks
    messages: dict[int, int] = field(default_factory=dict)  # channel id -> in intact records
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    metadata: list[Metadata] = field(default_factory=list)
    compression: str | None = None  # of the first intact chunk
    summary_start: int | None = None  # where an intact summary begins
    statistics: Statistics | None = None
    chunk_offsets: set[int] | None = None  # the chunk index of an intact summary
    summary_problem: str = ""
    data_problem: str = ""  # the data section CRC, where no damaged record explains it
    data_complete: bool = False  # the walk reached an intact data end record, no damage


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
    chunks_lost: int | None = None  # None: unknown
    chunks_lost_at_least: int = 0  # damaged chunk records seen
    messages_lost: int | None = None  # None: unknown
    messages_undefined: int = 0  # in intact chunks, but their channel's definition was lost
    bytes_total: int = 0
    bytes_skipped: int = 0
    damage: list[mcap_scan.Damage] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # damage that cost no message
    already_complete: bool = False

    def lost(self) -> str:
        """What was lost, in words."""
        if not self.damage and self.messages_lost == 0 and not self.messages_undefined:
            return "no message lost"
        chunks = (_plural(self.chunks_lost, "chunk") if self.chunks_lost is not None
                  else f"at least {_plural(self.chunks_lost_at_least, 'chunk')}"
                  if self.chunks_lost_at_least else "an unknown number of chunks")
        messages = (_plural(self.messages_lost, "message") if self.messages_lost is not None
                    else "an unknown number of messages (no intact summary or metadata.yaml "
                         "to count them)")
        undefined = (f" ({self.messages_undefined} of them in intact chunks whose channel "
                     f"definition was lost)" if self.messages_undefined else "")
        return (f"lost {chunks} and {messages}{undefined}, skipped "
                f"{_plural(self.bytes_skipped, 'byte')} in "
                f"{_plural(len(self.damage), 'damaged region')}")

    def line(self) -> str:
        """One line for the user."""
        if self.already_complete:
            return f"{self.directory}: bag is complete, nothing to recover"
        notes = "".join(f"; {note}" for note in self.notes)
        return (f"{self.directory}: recovered {self.messages} messages on {len(self.topics)} "
                f"topics from {self.chunks} intact chunks; {self.lost()}{notes}; the file as "
                f"found is kept as {self.damaged.name if self.damaged else '-'}")

    def region_lines(self) -> list[str]:
        """One line per damaged region (the first REGIONS_LISTED)."""
        lines = [f"  damaged {d.span}: {d.what}" for d in self.damage[:REGIONS_LISTED]]
        if len(self.damage) > REGIONS_LISTED:
            lines.append(f"  ... and {len(self.damage) - REGIONS_LISTED} more damaged regions")
        return lines


def find_source(directory: Path) -> tuple[Path, Path]:
    """(file to read, original name to restore) in a bag directory; RecoveryError if none."""
    if not directory.exists():
        raise RecoveryError(f"{directory}: no such directory")
    if not directory.is_dir():
        raise RecoveryError(f"{directory}: not a directory (give the bag directory)")
    damaged = sorted(directory.glob(f"*.mcap{DAMAGED_SUFFIX}"))
    if damaged:  # an earlier recovery was interrupted: start again from what was found
        original = damaged[0].with_name(damaged[0].name[:-len(DAMAGED_SUFFIX)])
        return damaged[0], original
    expected = directory / bag_file_name(directory)
    candidates = [expected] if expected.is_file() else sorted(
        p for p in directory.glob("*.mcap") if p.is_file())
    if not candidates:
        content = "empty" if not any(directory.iterdir()) else "has no .mcap file"
        raise RecoveryError(f"{directory}: nothing to recover (the directory is {content})")
    if len(candidates) > 1:
        raise RecoveryError(f"{directory}: several .mcap files {[p.name for p in candidates]}"
                            f"; split bags are not supported")
    return candidates[0], candidates[0]


def _count(survey: Survey, records: list[Any]) -> None:
    """Note the definitions and messages of intact records (a chunk's or top-level ones)."""
    for record in records:
        if isinstance(record, Schema):
            survey.schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            survey.channels.setdefault(record.id, record)
        elif isinstance(record, Message):
            survey.messages[record.channel_id] = survey.messages.get(record.channel_id, 0) + 1


def _read_summary(data: bytes, survey: Survey) -> None:
    """Definitions, statistics and chunk index from an intact summary section."""
    footer = mcap_scan.find_footer(data)
    if footer is None:
        survey.summary_problem = "no summary (no intact footer at the end of the file)"
        return
    summary = mcap_scan.read_summary(data, footer)
    if isinstance(summary, mcap_scan.Damage):
        survey.summary_problem = f"summary not used: {summary.what}"
        return
    start = footer.record.summary_start  # type: ignore[attr-defined]
    survey.summary_start = start or footer.offset
    if not summary:
        return
    survey.chunk_offsets = set()
    _count(survey, summary)  # its schemas and channels (a summary holds no messages)
    for record in summary:
        if isinstance(record, Statistics):
            survey.statistics = record
        elif isinstance(record, ChunkIndex):
            survey.chunk_offsets.add(record.chunk_start_offset)


def survey_file(data: bytes) -> Survey:
    """Walk a file once (resynchronizing after damage) and note what can be kept."""
    survey = Survey()
    _read_summary(data, survey)
    # Damage past the data section (an intact summary's start, or the data end record) is
    # the summary's: no message is lost there.
    data_end = survey.summary_start if survey.summary_start is not None else len(data)
    loose: list[mcap_scan.Record] = []  # schemas, channels, messages outside any chunk
    for item in mcap_scan.walk(data, resync=True, parse_chunks=True):
        if isinstance(item, mcap_scan.Damage):
            if item.start < data_end:
                survey.damage.append(item._replace(end=min(item.end, data_end)))
            elif not survey.summary_problem:
                survey.summary_problem = f"summary not used: {item.what}"
            continue
        if item.offset >= data_end:
            break
        record = item.record
        if isinstance(record, DataEnd):
            data_end = min(data_end, item.end)
            survey.data_complete = not survey.damage
            crc = record.data_section_crc
            if survey.data_complete and crc and mcap_scan.crc32(data, 0, item.offset) != crc:
                survey.data_problem = ("the data section checksum does not match: bytes "
                                       "between the chunks changed (message indexes?), every "
                                       "chunk is intact")
        elif isinstance(record, Chunk):
            survey.chunks += 1
            survey.sources.append(item.offset)
            if survey.compression is None:
                survey.compression = record.compression
            _count(survey, item.chunk_records or [])
        elif isinstance(record, (Message, Schema, Channel)):
            loose.append(item)
        elif isinstance(record, Metadata) and record.name == "rosbag2":
            survey.metadata.append(record)
    _keep_loose(survey, loose)
    return survey


def _keep_loose(survey: Survey, loose: list[mcap_scan.Record]) -> None:
    """Records outside chunks carry no CRC, and a damaged opcode can turn a message index
    into a plausible message (same channel id, exact length). So they count only where
    nothing better exists: definitions for ids no chunk or summary defines, messages only
    in a file without chunks (a chunked writer writes none); else they are damage."""
    for item in loose:
        record = item.record
        if isinstance(record, Schema):
            survey.schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            survey.channels.setdefault(record.id, record)
        elif survey.chunks == 0:
            survey.sources.append(item.offset)
            _count(survey, [record])
        else:
            survey.damage.append(mcap_scan.Damage(
                item.offset, item.end, f"a message record outside the chunks at byte "
                f"{item.offset}, in a chunked file: a damaged record, not kept"))
    survey.sources.sort()
    survey.damage.sort()


def _messages(data: bytes, offsets: list[int]) -> Iterator[Message]:
    """The messages of the intact chunks and top-level messages at ``offsets``, in order."""
    for offset in offsets:
        item = mcap_scan.read_record(data, offset, parse_chunk=True)
        records = item.chunk_records if isinstance(item.record, Chunk) else [item.record]
        for record in records or []:
            if isinstance(record, Message):
                yield record


def _custom(info: dict[str, Any] | None, records: list[Metadata]) -> dict[str, Any]:
    """``custom_data`` and ``ros_distro``: the old metadata.yaml's if it was readable, else
    the last ``rosbag2`` metadata record's whose values have the right types."""
    if info is not None:
        return info
    for record in reversed(records):
        try:
            data = yaml.safe_load(record.metadata.get("serialized_metadata", "")) or {}
        except yaml.YAMLError:
            continue
        if not isinstance(data, dict):
            continue
        custom = data.get("custom_data")
        if custom is None or (isinstance(custom, dict) and all(
                isinstance(k, str) and isinstance(v, str) for k, v in custom.items())):
            return data
    return {}


def _old_metadata(directory: Path, report: RecoveryReport) -> dict[str, Any] | None:
    """The old metadata.yaml if it is readable; otherwise the problem goes in the report."""
    if not (directory / metadata_file.FILE_NAME).exists():
        return None
    try:
        return metadata_file.load(directory)
    except metadata_file.MetadataError as error:
        report.notes.append(f"metadata.yaml was bad ({error}) and is rewritten")
        return None


def _is_readable(directory: Path) -> bool:
    """True when the bag reads without error, metadata.yaml included."""
    if not (directory / metadata_file.FILE_NAME).is_file():
        return False
    try:
        with BagReader(directory):
            return True
    except BagError:
        return False


def _write(data: bytes, survey: Survey, report: RecoveryReport, writer: BagWriter) -> None:
    """Write the kept messages; a channel without a usable type loses its messages."""
    topics: dict[int, int | None] = {}  # channel id in the source -> in the rebuilt file
    for message in _messages(data, survey.sources):
        channel_id = message.channel_id
        if channel_id not in topics:
            topics[channel_id] = _add_topic(writer, survey, channel_id)
        rebuilt = topics[channel_id]
        if rebuilt is None:
            report.messages_undefined += 1
            continue
        writer.write(rebuilt, message.data, message.log_time, message.publish_time,
                     message.sequence)
        topic = survey.channels[channel_id].topic
        report.topics[topic] = report.topics.get(topic, 0) + 1
        report.messages += 1


def _typed(survey: Survey, channel_id: int) -> tuple[Channel, Schema] | None:
    """A source channel and its schema, or None when either is unknown or has no type
    name (rosbag2 cannot describe such a topic)."""
    channel = survey.channels.get(channel_id)
    schema = survey.schemas.get(channel.schema_id) if channel else None
    if channel is None or schema is None or not schema.name:
        return None
    return channel, schema


def _add_topic(writer: BagWriter, survey: Survey, channel_id: int) -> int | None:
    """The rebuilt file's id for a source channel, or None if its type is not known."""
    typed = _typed(survey, channel_id)
    if typed is None:
        return None
    channel, schema = typed
    try:
        return writer.add_topic(
            channel.topic, schema.name,
            parse_qos_profiles(channel.metadata.get("offered_qos_profiles", "")),
            channel.metadata.get("topic_type_hash", ""),
            schema=(schema.encoding, schema.data.decode("utf-8")))
    except (ValueError, UnicodeDecodeError):  # a topic with two types, a schema not UTF-8
        return None


def _plural(count: int, noun: str) -> str:
    return f"{count} {noun}" if count == 1 else f"{count} {noun}s"


def _account(survey: Survey, info: dict[str, Any] | None, report: RecoveryReport) -> None:
    """Chunks, messages and bytes lost, as far as the file and old metadata tell."""
    report.damage = survey.damage
    report.bytes_skipped = sum(d.end - d.start for d in survey.damage)
    report.chunks_lost_at_least = sum(1 for d in survey.damage if d.chunk)
    if survey.data_complete:
        report.chunks_lost, report.messages_lost = 0, report.messages_undefined
    else:
        if survey.chunk_offsets is not None:
            report.chunks_lost = max(0, len(survey.chunk_offsets) - survey.chunks)
        total = (survey.statistics.message_count if survey.statistics is not None
                 else info["message_count"] if info is not None else None)
        if total is not None:
            report.messages_lost = max(0, total - report.messages)
    report.notes.extend(note for note in (survey.data_problem, survey.summary_problem)
                        if note)


def recover(directory: Path | str, compression: str = "keep") -> RecoveryReport:
    """Rebuild the bag in ``directory`` (see the module docstring); returns the report."""
    directory = Path(directory)
    if compression != "keep" and compression not in COMPRESSIONS:
        raise RecoveryError(f"compression must be keep or one of {sorted(COMPRESSIONS)}")
    source, original = find_source(directory)
    report = RecoveryReport(directory, source, bytes_total=source.stat().st_size)
    if _is_readable(directory):
        report.already_complete = True
        return report
    info = _old_metadata(directory, report)
    with mcap_scan.mapped(source) as data:
        survey = survey_file(data)
    if not any(_typed(survey, channel_id) for channel_id in survey.messages):
        first = survey.damage[0] if survey.damage else None
        why = f" ({first.span}: {first.what})" if first else ""
        what = ("no intact chunk with a message" if not survey.messages else
                f"the {sum(survey.messages.values())} messages of the intact chunks are on "
                "channels whose definition was lost")
        raise RecoveryError(f"{source}: nothing to recover: {what}{why}")
    chosen = survey.compression if compression == "keep" else compression
    chosen = "none" if chosen == "" else chosen if chosen in COMPRESSIONS else "zstd"
    previous = _custom(info, survey.metadata)
    if source == original:
        damaged = source.with_name(source.name + DAMAGED_SUFFIX)
        source.rename(damaged)
        source = damaged
    report.source = report.damaged = source
    rebuilt = directory / bag_file_name(directory)
    rebuilt.unlink(missing_ok=True)  # a rebuild that was interrupted
    (directory / metadata_file.FILE_NAME).unlink(missing_ok=True)
    writer = BagWriter(directory, compression=chosen, exist_ok=True,
                       custom_data=previous.get("custom_data") or None,
                       ros_distro=str(previous.get("ros_distro") or "jazzy"))
    try:
        with mcap_scan.mapped(source) as data:
            _write(data, survey, report, writer)
    except KeyboardInterrupt:
        # Ctrl-C: what was rebuilt so far would read as a complete bag and the next run
        # would keep it; without it, the next run starts again from the .damaged file.
        writer.close()
        rebuilt.unlink(missing_ok=True)
        (directory / metadata_file.FILE_NAME).unlink(missing_ok=True)
        raise
    finally:
        writer.close()
    report.rebuilt = rebuilt
    report.chunks = survey.chunks
    _account(survey, info, report)
    return report


@interruptible("recover")
def main(argv: list[str] | None = None) -> int:
    """``python -m mass_control.bag.recover DIR``: rebuild a damaged recording in place."""
    parser = argparse.ArgumentParser(
        prog="python -m mass_control.bag.recover",
        description="Rebuild a readable rosbag2 bag (MCAP) from a directory whose recording "
                    "was killed or damaged: every intact chunk is kept, before and after "
                    "damaged ones. The file as found is kept as <file>.mcap.damaged. Exit "
                    "codes: 0 recovered or already complete, 2 error.")
    parser.add_argument("directory", type=Path, help="the bag directory")
    parser.add_argument("--compression", default="keep",
                        choices=["keep", *sorted(COMPRESSIONS)],
                        help="chunk compression of the rebuilt file (default: as found)")
    arguments = parser.parse_args(argv)
    try:
        report = recover(arguments.directory, arguments.compression)
    except RecoveryError as error:
        print(f"recover: error: {' '.join(str(error).split())}", file=sys.stderr)
        return error.exit_code
    except OSError as error:
        print(f"recover: error: {arguments.directory}: {error.strerror or error}",
              file=sys.stderr)
        return EXIT_ERROR
    print(report.line())
    for line in report.region_lines():
        print(line)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
