"""Install sensor_drivers as an ament_python package."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'sensor_drivers'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE, ['PROTOCOLS.md', 'README.md']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Plume tracing maintainers',
    maintainer_email='maintainers@plume-tracing.org',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            # ENTRY_POINTS (keep one per line: 'name = module:main')
            'sim_wind_node = sensor_drivers.nodes.sim_wind_node:main',
            'serial_wind_node = sensor_drivers.nodes.serial_wind_node:main',
            'sim_odour_node = sensor_drivers.nodes.sim_odour_node:main',
            'serial_odour_node = sensor_drivers.nodes.serial_odour_node:main',
            'sim_range_bearing_node = sensor_drivers.nodes.sim_range_bearing_node:main',
            'serial_range_bearing_node = sensor_drivers.nodes.serial_range_bearing_node:main',
            'sim_salinity_node = sensor_drivers.nodes.sim_salinity_node:main',
            'serial_salinity_node = sensor_drivers.nodes.serial_salinity_node:main',
            'sim_gps_compass_node = sensor_drivers.nodes.sim_gps_compass_node:main',
            'serial_gps_compass_node = sensor_drivers.nodes.serial_gps_compass_node:main',
            'sim_modem_node = sensor_drivers.nodes.sim_modem_node:main',
            'serial_modem_node = sensor_drivers.nodes.serial_modem_node:main',
            'serial_base_node = sensor_drivers.nodes.serial_base_node:main',
            'wind_calibration_node = sensor_drivers.nodes.wind_calibration_node:main',
            'emulated_board_node = sensor_drivers.nodes.emulated_board_node:main',
        ],
    },
)
