"""The package's Fast DDS profile: a valid XML file that sets the reliable writers'
heartbeat to 100 ms, named for Fast DDS unless the user named a profile already."""

import xml.etree.ElementTree as ElementTree

import pytest

from mass_control.ros import dds_profile
from mass_control.ros.dds_profile import PROFILE_VARIABLES, package_profile, use_package_profile

NAMESPACE = {"dds": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def test_the_profile_is_the_default_writer_profile_with_a_100_ms_heartbeat():
    root = ElementTree.parse(package_profile()).getroot()
    writers = root.findall("dds:data_writer", NAMESPACE)
    assert [writer.get("is_default_profile") for writer in writers] == ["true"]
    period = writers[0].find("dds:times/dds:heartbeatPeriod", NAMESPACE)
    seconds = int(period.find("dds:sec", NAMESPACE).text)
    nanoseconds = int(period.find("dds:nanosec", NAMESPACE).text)
    assert seconds + nanoseconds * 1e-9 == pytest.approx(0.1)


def test_both_fast_dds_variables_are_set_when_none_is(monkeypatch):
    for name in PROFILE_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    chosen = use_package_profile()
    assert chosen == package_profile() and chosen.is_file()
    for name in PROFILE_VARIABLES:
        assert dds_profile.os.environ[name] == str(chosen)


@pytest.mark.parametrize("variable", PROFILE_VARIABLES)
def test_a_profile_the_user_named_is_kept(monkeypatch, tmp_path, variable):
    for name in PROFILE_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    mine = tmp_path / "mine.xml"
    monkeypatch.setenv(variable, str(mine))
    assert use_package_profile() is None
    assert dds_profile.os.environ[variable] == str(mine)
    assert all(name == variable or name not in dds_profile.os.environ
               for name in PROFILE_VARIABLES)
