"""Install formation_control as an ament_python package."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'formation_control'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        # workspace-level configuration owned by this package (docs/CONTRACTS.md)
        ('share/' + PACKAGE + '/config/formations', glob('../../config/formations/*.yaml')),
        ('share/' + PACKAGE + '/config/params', glob('../../config/params/tracer_*.yaml')
         + glob('../../config/params/baseline_*.yaml')),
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
            'tracer_node = formation_control.tracer_node:main',
            'baseline_node = formation_control.baseline_node:main',
        ],
    },
)
