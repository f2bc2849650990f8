"""BagReader on damaged bags: one line naming the bag, what is wrong and where, never a
traceback (issue 12, finding 2). The bag is a small SIL recording (302 messages, 10 chunks)."""

import shutil

import pytest
import yaml
from bag_damage import flipped, layout, mcap_file, sil_messages, write_bag
from ros_harness import ROSBAG2_BAGS

from mass_control.bag import mcap_scan
from mass_control.bag.reader import BagError, BagReader

HINT = "python -m mass_control.bag.recover"


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory):
    directory = write_bag(tmp_path_factory.mktemp("small") / "small", sil_messages(0.05),
                          chunk_size=8192, flush_period_ns=None)
    return directory, layout(mcap_file(directory))


def open_error(bag) -> str:
    """The BagError of opening and reading ``bag`` (it must be one line)."""
    with pytest.raises(BagError) as caught, BagReader(bag) as reader:
        list(reader.messages())
    text = str(caught.value)
    assert "\n" not in text and text.startswith(f"{bag}: "), text
    return text


def damaged(small_bag, tmp_path, data_of) -> object:
    original, bag_layout = small_bag
    bag = shutil.copytree(original, tmp_path / "bag")
    path = mcap_file(bag)
    path.write_bytes(data_of(path.read_bytes(), bag_layout))
    return bag


def test_the_bag_has_several_chunks_and_reads(small_bag):
    original, bag_layout = small_bag
    assert len(bag_layout.chunks) == 10 and bag_layout.total == 302
    with BagReader(original) as reader:
        assert sum(1 for _ in reader.messages()) == 302


def _chunk(n, offset):
    return lambda data, lay: flipped(data, [(lay.chunks[n].start + offset, 1, 0x40)])


def _at(n):
    return lambda lay: f"chunk {n + 1} at byte {lay.chunks[n].start}: "


FILE_DAMAGE = {  # name: (damage, fragments of the message: text, or text of the layout)
    "cut in half": (lambda data, lay: data[:len(data) // 2],
                    ["truncated bag (small_0.mcap)",
                     lambda lay: f"the file ends at byte {lay.size // 2}", HINT]),
    "cut in the summary": (lambda data, lay: data[:lay.summary_start + 10],
                           ["truncated bag", "inside the schema record"]),
    "cut by one byte": (lambda data, lay: data[:-1], ["truncated bag", "closing magic"]),
    "cut after the data": (lambda data, lay: data[:lay.summary_start],
                           ["truncated bag", "without summary and footer"]),
    "chunk data": (_chunk(4, 200), ["corrupt bag", _at(4)]),
    "chunk CRC": (_chunk(2, 9 + 24), [_at(2), "checksum mismatch"]),
    "chunk length": (_chunk(1, 2), [lambda lay: f"at byte {lay.chunks[1].start}"]),
    "chunk compression": (_chunk(6, 9 + 32 + 1), [_at(6), "unknown compression"]),
    "message index": (lambda data, lay: flipped(data, [(lay.chunks[3].end + 30, 1, 1)]),
                      ["data section checksum mismatch", "every chunk is intact"]),
    "summary": (lambda data, lay: flipped(data, [(lay.summary_start + 100, 4, 0xFF)]),
                ["summary section checksum mismatch"]),
    "footer": (lambda data, lay: flipped(data, [(len(data) - 8 - 20, 1, 0x08)]),
               ["summary section checksum mismatch"]),
    "magic": (lambda data, lay: flipped(data, [(3, 1, 0x20)]), ["bad magic bytes"]),
    "closing magic": (lambda data, lay: flipped(data, [(len(data) - 2, 1, 0x20)]),
                      ["bad magic bytes after the footer"]),
    "empty file": (lambda data, lay: b"", ["empty file"]),
    "junk": (lambda data, lay: b"no MCAP at all" * 10, ["corrupt bag", "bad magic"]),
}


@pytest.mark.parametrize("case", FILE_DAMAGE)
def test_a_damaged_file_is_named_with_where(small_bag, tmp_path, case):
    damage, fragments = FILE_DAMAGE[case]
    text = open_error(damaged(small_bag, tmp_path, damage))
    for fragment in fragments:
        fragment = fragment if isinstance(fragment, str) else fragment(small_bag[1])
        assert fragment in text, (fragment, text)


def test_a_bare_damaged_file_gets_the_recovery_hint(small_bag, tmp_path):
    original, bag_layout = small_bag
    bare = tmp_path / "bare.mcap"
    bare.write_bytes(_chunk(0, 100)(mcap_file(original).read_bytes(), bag_layout))
    text = open_error(bare)
    assert _at(0)(bag_layout) in text and "copy it into an empty directory" in text


def test_verify_accepts_what_rosbag2_wrote():
    for path in (ROSBAG2_BAGS / "talker.mcap", ROSBAG2_BAGS / "cdr_test" / "cdr_test_0.mcap"):
        mcap_scan.verify(path)


def _info(bag):
    return yaml.safe_load((bag / "metadata.yaml").read_text())


def _edit(edit):
    """A metadata.yaml damage: ``edit(info)`` changes the mapping in place."""
    def damage(bag):
        document = _info(bag)
        edit(document["rosbag2_bagfile_information"])
        (bag / "metadata.yaml").write_text(yaml.safe_dump(document))
    return damage


def _text(text):
    return lambda bag: (bag / "metadata.yaml").write_bytes(text)


def _topic(key, value):
    return _edit(lambda info: info["topics_with_message_count"][1]["topic_metadata"].update(
        {key: value}))


METADATA_DAMAGE = {
    "not YAML": (_text(b"rosbag2_bagfile_information: {version: 9\n"),
                 "not valid YAML at line 2"),
    "not UTF-8": (_text(b"rosbag2_bagfile_information:\n  version: \xff\n"), "not UTF-8"),
    "empty": (_text(b""), "bad metadata.yaml: empty file"),
    "a list": (_text(b"- 1\n- 2\n"), "expected a mapping rosbag2_bagfile_information"),
    "version 10": (_edit(lambda info: info.update(version=10)),
                   "version 10 is not a rosbag2 metadata version this reader knows"),
    "version a string": (_edit(lambda info: info.update(version="9")),
                         "version: expected an integer, got a string ('9')"),
    "no message_count": (_edit(lambda info: info.pop("message_count")),
                         "message_count: missing"),
    "topic name a number": (_topic("name", 5), "topics_with_message_count[1].topic_metadata"
                                               ".name: expected a non-empty string"),
    "depth a string": (_edit(lambda info: info["topics_with_message_count"][0][
        "topic_metadata"]["offered_qos_profiles"][0].update(depth="ten")),
        "offered_qos_profiles[0].depth: expected an integer >= 0"),
    "custom_data a list": (_edit(lambda info: info.update(custom_data=["a"])),
                           "custom_data: expected a mapping, got a list"),
    "a file that does not exist": (
        _edit(lambda info: info.update(relative_file_paths=["gone_0.mcap"])),
        "relative_file_paths[0]: 'gone_0.mcap' is not a file in the bag directory"),
    "a topic renamed": (_topic("name", "/odomx"), "it does not list topic"),
    "a type changed": (_topic("type", "std_msgs/msg/String"), "it does not list topic"),
    "a count changed": (_edit(lambda info: info["topics_with_message_count"][2].update(
        message_count=49)), "has 49 messages, the storage files hold 50 of it"),
    "the total changed": (_edit(lambda info: info.update(message_count=303)),
                          "message_count 303, the storage files hold 302"),
    "the duration changed": (_edit(lambda info: info["duration"].update(nanoseconds=1)),
                             "starting_time and duration (0 ns, 1 ns) differ"),
}


@pytest.mark.parametrize("case", METADATA_DAMAGE)
def test_a_bad_metadata_yaml_is_named_with_the_key(small_bag, tmp_path, case):
    damage, fragment = METADATA_DAMAGE[case]
    bag = shutil.copytree(small_bag[0], tmp_path / "bag")
    damage(bag)
    text = open_error(bag)
    assert "bad metadata.yaml: " in text and fragment in text, text
    assert text.endswith(f"{HINT} {bag}")


def test_a_directory_without_mcap_files_is_named(tmp_path):
    (tmp_path / "notes.txt").write_text("x")
    with pytest.raises(BagError, match=r"neither metadata\.yaml nor an \.mcap file"):
        BagReader(tmp_path)
