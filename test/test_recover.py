"""``recover`` on damaged bags: every intact chunk kept, before and after a damaged one.

Issue 12, finding 2: a 5 s SIL bag (1 kHz, the recorder's 0.2 s flushes: 25 chunks) with 8
bytes flipped near the start or 64 bytes in the middle ended ``recover`` in a ZstdError
traceback. What must be kept is computed from the original file's chunk index with the mcap
library (test/bag_damage.py); the rebuilt bag is read back with mcap and with BagReader.
"""

import shutil
import subprocess
import sys

import pytest
import yaml
from bag_damage import (
    damaged_copy,
    flipped,
    layout,
    mcap_file,
    recorded,
    sil_messages,
    write_bag,
)
from ros_harness import REPO, child_env

from mass_control.bag import recover as recover_module
from mass_control.bag.reader import BagError, BagReader
from mass_control.bag.recover import RecoveryError, recover
from mass_control.bag.writer import BagWriter

SIL_S = 5.0


@pytest.fixture(scope="module")
def sil_bag(tmp_path_factory):
    """The 5 s SIL recording, its file's layout and messages."""
    directory = write_bag(tmp_path_factory.mktemp("sil") / "sil", sil_messages(SIL_S))
    path = mcap_file(directory)
    return directory, layout(path), recorded(path)


def reported_cases(sil_layout):
    """The two damages of the issue: 8 bytes inside the first chunk's compressed data (near
    the start of the file), 64 bytes inside the middle chunk's (13 of 25)."""
    middle = sil_layout.chunks[len(sil_layout.chunks) // 2]
    return {"8 bytes near the start": [(sil_layout.chunks[0].start + 512, 8, 0xFF)],
            "64 bytes in the middle": [((middle.start + middle.end) // 2, 64, 0xFF)]}


def run_module(module, *args):
    return subprocess.run([sys.executable, "-m", module, *map(str, args)], cwd=REPO,
                          env=child_env(), capture_output=True, text=True, timeout=120,
                          check=False)


def assert_one_error_line(result, bag, *fragments):
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and f"error: {bag}: " in lines[0], result.stderr
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])


def test_the_sil_bag_has_the_recorders_chunks(sil_bag):
    _, sil_layout, messages = sil_bag
    assert len(sil_layout.chunks) == 25  # 5 s / 0.2 s flush period
    assert sil_layout.total == sum(messages.values()) > 30_000


@pytest.mark.parametrize("case", ["8 bytes near the start", "64 bytes in the middle"])
def test_recover_keeps_every_intact_chunk_of_the_reported_cases(sil_bag, tmp_path, case):
    original, sil_layout, messages = sil_bag
    flips = reported_cases(sil_layout)[case]
    data = flipped(mcap_file(original).read_bytes(), flips)
    bag = damaged_copy(original, tmp_path / "bag", data)
    expected = sil_layout.salvageable([(p, p + n) for p, n, _ in flips])
    assert expected < sil_layout.total  # a chunk was hit: something is lost

    report = recover(bag)

    assert report.messages == expected
    assert report.messages_lost == sil_layout.total - expected
    assert report.chunks_lost == 1 and report.chunks == len(sil_layout.chunks) - 1
    rebuilt = recorded(mcap_file(bag))
    assert sum(rebuilt.values()) == expected and not rebuilt - messages  # nothing invented
    with BagReader(bag) as reader:
        assert sum(1 for _ in reader.messages()) == expected


def test_damage_between_the_chunks_loses_nothing_but_is_reported(sil_bag, tmp_path):
    """The middle byte of the file is in the message indexes after a chunk (about a third
    of a SIL bag): no reader uses them, the data section CRC still tells."""
    original, sil_layout, _ = sil_bag
    middle = sil_layout.size // 2
    assert not any(c.start <= middle < c.end for c in sil_layout.chunks)
    bag = damaged_copy(original, tmp_path / "bag",
                       flipped(mcap_file(original).read_bytes(), [(middle, 64, 0xFF)]))
    with pytest.raises(BagError, match="data section checksum mismatch"):
        BagReader(bag).open()
    report = recover(bag)
    assert report.messages == sil_layout.total and report.messages_lost == 0
    assert report.chunks_lost == 0 and "data section checksum does not match" in report.line()


def test_the_first_chunk_lost_takes_no_definitions_with_it(sil_bag, tmp_path):
    """Schemas and channels are written in the first chunk; the summary repeats them."""
    original, sil_layout, _ = sil_bag
    first = sil_layout.chunks[0]
    assert first.channels, "the first chunk defines the channels"
    flips = [(first.start + 512, 8, 0xFF)]
    bag = damaged_copy(original, tmp_path / "bag",
                       flipped(mcap_file(original).read_bytes(), flips))
    report = recover(bag)
    assert report.messages == sil_layout.total - sum(first.messages.values())
    assert report.messages_undefined == 0


@pytest.mark.parametrize("case", ["8 bytes near the start", "64 bytes in the middle"])
def test_every_command_answers_the_reported_cases_with_one_line(sil_bag, tmp_path, case):
    original, sil_layout, _ = sil_bag
    flips = reported_cases(sil_layout)[case]
    bag = damaged_copy(original, tmp_path / "bag",
                       flipped(mcap_file(original).read_bytes(), flips))
    for module, *args in (("mass_control.evaluate", "--json"), ("mass_control.nodes.replay",),
                          ("mass_control.bag.reader",)):
        result = run_module(module, bag, *args)
        assert_one_error_line(result, bag, "corrupt bag", "at byte",
                              f"python -m mass_control.bag.recover {bag}")
        assert result.stdout == ""
    result = run_module("mass_control.bag.recover", bag)
    assert result.returncode == 0 and "Traceback" not in result.stderr, result.stderr
    assert "lost 1 chunk and" in result.stdout and "damaged bytes" in result.stdout
    assert run_module("mass_control.evaluate", bag, "--json").returncode == 0


def test_a_killed_recording_damaged_in_the_middle_keeps_the_chunks_after_it(sil_bag,
                                                                            tmp_path):
    """No summary (killed writer) and a damaged middle chunk: later chunks are kept, and the
    channels come from the first chunk."""
    original, sil_layout, _ = sil_bag
    middle = sil_layout.chunks[12]
    cut = sil_layout.chunks[-1].start + 100  # inside the last chunk
    data = flipped(mcap_file(original).read_bytes()[:cut], [(middle.start + 200, 16, 0x55)])
    bag = tmp_path / "killed"
    bag.mkdir()
    (bag / "killed_0.mcap").write_bytes(data)
    report = recover(bag)
    assert report.messages == sil_layout.salvageable([(middle.start + 200, middle.start + 216)],
                                                     size_after=cut)
    assert report.messages_lost is None  # no summary, no metadata.yaml: cannot be counted
    assert "an unknown number of messages" in report.line()
    assert len(report.damage) == 2 and report.damage[-1].truncated


def test_a_damaged_length_field_is_skipped_to_the_next_chunk(sil_bag, tmp_path):
    """With the framing of a chunk broken, the walk searches for the next chunk record."""
    original, sil_layout, _ = sil_bag
    chunk = sil_layout.chunks[3]
    flips = [(chunk.start + 1, 4, 0x11)]  # its record length
    bag = damaged_copy(original, tmp_path / "bag",
                       flipped(mcap_file(original).read_bytes(), flips))
    report = recover(bag)
    assert report.messages == sil_layout.total - sum(chunk.messages.values())
    assert report.damage[0].start == chunk.start
    assert report.damage[0].end >= chunk.end  # up to the next chunk (after message indexes)


def test_a_message_index_whose_opcode_became_a_message_is_not_kept(sil_bag, tmp_path):
    """0x07 ^ 0x02 = 0x05: a message index read as a message has a valid channel id and
    fills its record exactly; outside the chunks of a chunked file it is damage."""
    original, sil_layout, messages = sil_bag
    index_at = sil_layout.chunks[5].end  # the first message index after chunk 6
    data = mcap_file(original).read_bytes()
    assert data[index_at] == 0x07
    bag = damaged_copy(original, tmp_path / "bag", flipped(data, [(index_at, 1, 0x02)]))
    report = recover(bag)
    assert report.messages == sil_layout.total and not recorded(mcap_file(bag)) - messages
    assert [d.start for d in report.damage] == [index_at]
    assert "a message record outside the chunks" in report.damage[0].what


def test_bad_magic_loses_nothing(sil_bag, tmp_path):
    original, sil_layout, _ = sil_bag
    bag = damaged_copy(original, tmp_path / "bag",
                       flipped(mcap_file(original).read_bytes(), [(0, 8, 0xA5)]))
    with pytest.raises(BagError, match="bad magic"):
        BagReader(bag).open()
    report = recover(bag)
    assert report.messages == sil_layout.total and report.messages_lost == 0


def test_a_broken_metadata_yaml_is_rewritten_from_the_intact_file(sil_bag, tmp_path):
    original, sil_layout, _ = sil_bag
    bag = shutil.copytree(original, tmp_path / "bag")
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 9\n")
    report = recover(bag)
    assert report.messages == sil_layout.total and "no message lost" in report.line()
    assert "metadata.yaml was bad" in report.line()
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["message_count"] == sil_layout.total
    assert recover(bag).already_complete


def test_nothing_recoverable_is_one_line_exit_2(tmp_path):
    bag = tmp_path / "junk"
    bag.mkdir()
    (bag / "junk_0.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 40)
    with pytest.raises(RecoveryError, match="nothing to recover"):
        recover(bag)
    result = run_module("mass_control.bag.recover", bag)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.count("\n") == 1 and "recover: error: " in result.stderr
    assert (bag / "junk_0.mcap").exists(), "a file with nothing to keep is left as it was"


def test_a_recovery_interrupted_while_writing_is_done_again_from_the_damaged_file(
        sil_bag, tmp_path, monkeypatch):
    """Ctrl-C during the rebuild leaves the file as found (``*.mcap.damaged``) and no partial
    rebuild: that one, closed by the writer, read as a complete bag of fewer messages, and
    the next run answered "bag is complete, nothing to recover" (2026-12-15)."""
    original, sil_layout, _ = sil_bag
    bag = damaged_copy(original, tmp_path / "bag", mcap_file(original).read_bytes()[:-2000])

    class InterruptedWriter(BagWriter):
        """Ctrl-C after the first 1000 messages of the rebuild."""

        def write(self, *args, **kwargs):
            if self.message_count == 1000:
                raise KeyboardInterrupt
            return super().write(*args, **kwargs)

    with monkeypatch.context() as patch:
        patch.setattr(recover_module, "BagWriter", InterruptedWriter)
        with pytest.raises(KeyboardInterrupt):
            recover(bag)
    assert [p.name for p in bag.iterdir()] == [mcap_file(original).name + ".damaged"]
    report = recover(bag)
    assert not report.already_complete
    assert report.messages == sil_layout.total and report.messages_lost == 0
    with BagReader(bag) as reader:
        assert sum(1 for _ in reader.messages()) == sil_layout.total
