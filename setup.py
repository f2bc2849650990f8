"""Setup script of the mass_control ament_python package."""

import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'mass_control'
here = os.path.dirname(os.path.abspath(__file__))


def tree_data_files(src_dir, dest_dir):
    """Return data_files entries installing every file under src_dir into dest_dir.

    Sub-folders are kept. The list is computed at setup time, so new files (e.g. YAML
    configurations) are picked up without editing this script. Paths are relative to the
    package root, as setuptools requires.
    """
    entries = []
    root = os.path.join(here, src_dir)
    if not os.path.isdir(root):
        return entries
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d != '__pycache__')
        files = sorted(
            os.path.relpath(os.path.join(dirpath, f), here)
            for f in filenames
            if not f.endswith(('.pyc', '~'))
        )
        if not files:
            continue
        rel = os.path.relpath(dirpath, root)
        target = dest_dir if rel == os.curdir else os.path.join(dest_dir, rel)
        entries.append((target, files))
    return entries


def launch_data_files():
    """Return the data_files entry for launch/*.launch.py, or nothing if there is none."""
    files = sorted(
        os.path.relpath(p, here) for p in glob(os.path.join(here, 'launch', '*.launch.py'))
    )
    return [(os.path.join('share', package_name, 'launch'), files)] if files else []


data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]
data_files += tree_data_files('config', os.path.join('share', package_name, 'config'))
data_files += launch_data_files()

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(where=here, exclude=['test', 'test.*', 'bench', 'bench.*',
                                                 'tools', 'tools.*']),
    data_files=data_files,
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='mass_control developers',
    maintainer_email='maintainers@users.noreply.masscontrol.example',
    description='Sliding-mode trajectory tracking control of a surface vessel on ROS 2',
    license='Apache-2.0',
    # An extra, not the old setup() keyword for test requirements: setuptools >= 72 drops
    # that one silently and colcon then runs no test (build notes, pitfall 1).
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'plant = mass_control.nodes.plant:main',
            'controller = mass_control.nodes.controller:main',
            'recorder = mass_control.nodes.recorder:main',
            'reference = mass_control.nodes.reference:main',
            'simulate = mass_control.simulate:main',
            'evaluate = mass_control.evaluate:main',
            'sil = mass_control.sil:main',
            'replay = mass_control.nodes.replay:main',
            'vessel_bridge = mass_control.nodes.vessel_bridge:main',
            'fake_vessel = mass_control.bridge.fake_vessel:main',
            'frame_adapter = mass_control.nodes.frame_adapter:main',
            'campaign = mass_control.campaign.__main__:main',
            'foxglove = mass_control.nodes.foxglove:main',
            'viz = mass_control.nodes.viz:main',
        ],
    },
)
