"""Install plume_bringup as an ament_python package."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'plume_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Plume tracing maintainers',
    maintainer_email='maintainers@plume-tracing.org',
    description=open('package.xml').read().split('<description>')[1].split('</description>')[0],
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'plume-launch = plume_bringup.launcher:main',
            'plume-analyze = plume_bringup.analyze:main',
            'plume-run = plume_bringup.runner:main',
            'plume-record = plume_bringup.recorder:main',
            'robot_host = plume_bringup.robot_host:main',
        ],
    },
)
