"""Packaging checks: package.xml, setup.cfg/setup.py, and a real colcon build's install tree.

The colcon build runs in a temporary workspace (``src/mass_control`` -> repo root), so these
tests do not depend on ``make build`` having run and leave nothing behind in the repo.
"""

import os
import xml.etree.ElementTree as ET

import pytest
from ros_harness import PKG, REPO, output, run_installed

EXEC_DEPENDS = [
    'rclpy',
    'nav_msgs',
    'geometry_msgs',
    'trajectory_msgs',
    'diagnostic_msgs',
    'rosgraph_msgs',
    'lifecycle_msgs',
    'std_srvs',
    'builtin_interfaces',
    'python3-numpy',
    'python3-yaml',
    'python3-matplotlib',
    'visualization_msgs',
    'std_msgs',
]

def _config_files():
    config = REPO / 'config'
    if not config.is_dir():
        return []
    return sorted(
        p.relative_to(config)
        for p in config.rglob('*')
        if p.is_file() and '__pycache__' not in p.parts and not p.name.endswith(('.pyc', '~'))
    )


# --- (a) package.xml -------------------------------------------------------------------------


@pytest.fixture(scope='module')
def package_xml():
    return ET.parse(REPO / 'package.xml').getroot()


def test_package_xml_format_and_name(package_xml):
    assert package_xml.tag == 'package'
    assert package_xml.get('format') == '3'
    assert package_xml.findtext('name') == PKG
    assert package_xml.findtext('version') == '0.1.0'
    assert package_xml.findtext('license') == 'Apache-2.0'
    assert (package_xml.findtext('description') or '').strip()
    maintainer = package_xml.find('maintainer')
    assert maintainer is not None
    assert maintainer.get('email')


def test_package_xml_build_type(package_xml):
    assert package_xml.findtext('export/build_type') == 'ament_python'


@pytest.mark.parametrize('dep', EXEC_DEPENDS)
def test_package_xml_exec_depend(package_xml, dep):
    deps = [e.text.strip() for e in package_xml.findall('exec_depend') if e.text]
    assert dep in deps, f'exec_depend {dep!r} missing from package.xml (has {deps})'


def test_package_xml_test_depend(package_xml):
    deps = [e.text.strip() for e in package_xml.findall('test_depend') if e.text]
    assert 'python3-pytest' in deps


# --- (b), (c) setup.cfg / setup.py -----------------------------------------------------------


def _cfg_keys(section):
    import configparser

    cfg = configparser.RawConfigParser()
    cfg.optionxform = str  # keep the keys exactly as written (dash vs underscore)
    cfg.read(REPO / 'setup.cfg', encoding='utf-8')
    assert cfg.has_section(section), f'setup.cfg has no [{section}] section'
    return dict(cfg.items(section))


def test_setup_cfg_script_dir():
    keys = _cfg_keys('develop')
    assert 'script-dir' not in keys, 'use script_dir (dashed keys warn on new setuptools)'
    assert keys.get('script_dir', '').strip() == f'$base/lib/{PKG}'


def test_setup_cfg_install_scripts():
    keys = _cfg_keys('install')
    assert 'install-scripts' not in keys, 'use install_scripts (dashed keys warn)'
    assert keys.get('install_scripts', '').strip() == f'$base/lib/{PKG}'


def test_setup_py_has_no_tests_require():
    # setuptools >= 72 drops tests_require silently; colcon then runs 0 tests and passes.
    text = (REPO / 'setup.py').read_text(encoding='utf-8')
    assert 'tests_require' not in text
    assert 'extras_require' in text


# --- (d), (e) a real colcon build ------------------------------------------------------------


def test_install_has_simulate_executable(colcon_install):
    exe = colcon_install / PKG / 'lib' / PKG / 'simulate'
    assert exe.is_file(), f'{exe} missing'
    assert os.access(exe, os.X_OK), f'{exe} is not executable'


def test_install_has_ament_index_marker(colcon_install):
    marker = colcon_install / PKG / 'share' / 'ament_index' / 'resource_index' / 'packages' / PKG
    assert marker.is_file(), f'{marker} missing: ros2 run would not find the package'


def test_install_has_package_xml(colcon_install):
    installed = colcon_install / PKG / 'share' / PKG / 'package.xml'
    assert installed.is_file()
    assert installed.read_bytes() == (REPO / 'package.xml').read_bytes()


def test_install_has_every_config_file(colcon_install):
    share_config = colcon_install / PKG / 'share' / PKG / 'config'
    missing = [str(rel) for rel in _config_files() if not (share_config / rel).is_file()]
    assert not missing, f'config files not installed under {share_config}: {missing}'


def test_installed_simulate_help_runs(colcon_install):
    # Exec the file directly, as `ros2 run mass_control simulate --help` does.
    proc = run_installed(colcon_install, 'simulate', '--help')
    assert proc.returncode == 0, output(proc)
    assert 'usage' in (proc.stdout + proc.stderr).lower(), output(proc)


@pytest.mark.parametrize('name', ['plant', 'controller', 'reference', 'recorder', 'evaluate',
                                  'sil', 'replay', 'simulate', 'vessel_bridge', 'fake_vessel',
                                  'frame_adapter', 'foxglove', 'viz'])
def test_install_has_node_executables(colcon_install, name):
    exe = colcon_install / PKG / 'lib' / PKG / name
    assert exe.is_file() and os.access(exe, os.X_OK), f'{exe} missing or not executable'


def test_install_has_the_launch_file(colcon_install):
    installed = colcon_install / PKG / 'share' / PKG / 'launch' / 'sil.launch.py'
    assert installed.read_bytes() == (REPO / 'launch' / 'sil.launch.py').read_bytes()
