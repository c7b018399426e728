"""Install range_follower as an ament_python package."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'range_follower'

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
            # ENTRY_POINTS (keep one per line: 'name = module:main')
            'follower_node = range_follower.follower_node:main',
            'leader_node = range_follower.leader_node:main',
        ],
    },
)
