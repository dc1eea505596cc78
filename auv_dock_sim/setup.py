from setuptools import find_packages, setup

package_name = 'auv_dock_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'tests', 'tests.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='auv-dock maintainers',
    maintainer_email='auv-dock@example.org',
    description='AUV docking simulation: 6-DoF model, sensors, scenarios, MCAP, campaigns, '
    'and their auv-dock commands.',
    license='Apache-2.0',
    # colcon test picks its pytest step from this (tests_require is no longer a setuptools option);
    # which tests run is setup.cfg's [tool:pytest] testpaths. The configuration the console scripts
    # read is installed by auv_dock_guidance (share/auv_dock_guidance/config).
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'vehicle_sim = auv_dock_sim.nodes.vehicle_sim:main',
            'mcap_recorder = auv_dock_sim.nodes.mcap_recorder:main',
            'mcap_replay = auv_dock_sim.nodes.mcap_replay:main',
        ],
        # sub-commands of auv-dock, the console script of auv_dock_guidance (its cli.py)
        'auv_dock.commands': [
            'demo = auv_dock_sim.commands.demo:register',
            'sitl = auv_dock_sim.commands.sitl:register',
            'campaign = auv_dock_sim.commands.campaign:register',
            'report = auv_dock_sim.commands.report:register',
            'replay = auv_dock_sim.commands.replay:register',
            'recover = auv_dock_sim.commands.recover:register',
        ],
    },
)
