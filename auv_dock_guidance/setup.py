import os

from setuptools import find_packages, setup

package_name = 'auv_dock_guidance'


def config_data_files(root: str = os.path.join('..', 'config')) -> list[tuple[str, list[str]]]:
    """data_files entries installing every file under the repository's config/ (all subdirectories,
    recursively) to share/auv_dock_guidance/config/, where core.config.default_config_dir() looks in
    an installed package (colcon). Paths stay relative: colcon requires relative data_files."""
    if not os.path.isdir(os.path.join(root, 'vehicles')):
        raise SystemExit(
            f"{package_name}: the configuration directory {root}/ is missing "
            "(it sits beside the package in the auv-dock repository)"
        )
    entries = []
    for directory, subdirs, files in os.walk(root):
        subdirs[:] = sorted(d for d in subdirs if not d.startswith(('.', '__')))
        sources = sorted(
            os.path.join(directory, f)
            for f in files
            if not f.startswith('.') and not f.endswith('~')
        )
        if sources:
            rel = os.path.relpath(directory, root)
            entries.append(
                (os.path.normpath(os.path.join('share', package_name, 'config', rel)), sources)
            )
    return entries


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'tests', 'tests.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        *config_data_files(),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='auv-dock maintainers',
    maintainer_email='auv-dock@example.org',
    description='AUV docking guidance: trajectory generation, replanning, control, estimation.',
    license='Apache-2.0',
    # colcon test picks its pytest step from this (tests_require is no longer a setuptools option);
    # which tests run is setup.cfg's [tool:pytest] testpaths.
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'auv-dock = auv_dock_guidance.cli:main',
            'dock_estimator = auv_dock_guidance.nodes.dock_estimator:main',
            'idvd_planner = auv_dock_guidance.nodes.idvd_planner:main',
            'dock_controller = auv_dock_guidance.nodes.dock_controller:main',
        ],
        # sub-commands of auv-dock (auv_dock_guidance/cli.py); auv_dock_sim adds its own
        'auv_dock.commands': [
            'plan = auv_dock_guidance.commands.plan:register',
            'compare = auv_dock_guidance.commands.compare:register',
        ],
    },
)
