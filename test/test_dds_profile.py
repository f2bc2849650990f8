"""The package's Fast DDS profile for realtime runs: a valid XML file that sets the reliable
writers' heartbeat to 100 ms, named in a child environment unless one is named already."""

import xml.etree.ElementTree as ElementTree

import pytest

from mass_control.ros.dds_profile import PROFILE_VARIABLES, package_profile, with_realtime_profile

NAMESPACE = {"dds": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}


def test_the_profile_is_the_default_writer_profile_with_a_100_ms_heartbeat():
    root = ElementTree.parse(package_profile()).getroot()
    writers = root.findall("dds:data_writer", NAMESPACE)
    assert [writer.get("is_default_profile") for writer in writers] == ["true"]
    period = writers[0].find("dds:times/dds:heartbeatPeriod", NAMESPACE)
    seconds = int(period.find("dds:sec", NAMESPACE).text)
    nanoseconds = int(period.find("dds:nanosec", NAMESPACE).text)
    assert seconds + nanoseconds * 1e-9 == pytest.approx(0.1)


def test_both_fast_dds_variables_name_it_when_none_is_set():
    environment = with_realtime_profile({"ROS_DOMAIN_ID": "7"})
    assert environment["ROS_DOMAIN_ID"] == "7"
    assert [environment[name] for name in PROFILE_VARIABLES] == [str(package_profile())] * 2


@pytest.mark.parametrize("variable", PROFILE_VARIABLES)
def test_a_profile_the_user_named_is_kept(variable):
    mine = {variable: "/home/user/my_profile.xml"}
    assert with_realtime_profile(mine) == mine
