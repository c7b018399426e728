"""Linters as tests: PEP 8 at 99 columns (ament style), numpy docstrings, package.xml validity."""

import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PYTHON_TREES = [str(p) for p in [ROOT / 'src', ROOT / 'test', ROOT / 'tools', ROOT / 'conftest.py']
                if p.exists()]
PACKAGES = sorted(p.parent for p in (ROOT / 'src').glob('*/package.xml'))


def test_flake8_99_columns():
    """Every Python file passes flake8 with ament_flake8's line length of 99."""
    result = subprocess.run(
        [sys.executable, '-m', 'flake8', '--max-line-length=99',
         '--extend-exclude=build,install,log,.venv', *PYTHON_TREES],
        capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, f'flake8 findings:\n{result.stdout}{result.stderr}'


def test_docstrings_numpy_convention():
    """Public modules, classes and functions in src/ carry numpy-style docstrings."""
    result = subprocess.run(
        [sys.executable, '-m', 'pydocstyle', '--convention=numpy',
         '--add-ignore=D100,D104,D105,D107,D205,D400,D401',
         '--match=(?!test_|setup).*\\.py', str(ROOT / 'src')],
        capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, f'pydocstyle findings:\n{result.stdout}{result.stderr}'


@pytest.mark.parametrize('package_dir', PACKAGES, ids=[p.name for p in PACKAGES])
def test_package_xml_valid(package_dir):
    """Each package.xml is format 3, parses with catkin_pkg and names itself as its folder."""
    from catkin_pkg.package import parse_package
    package = parse_package(str(package_dir / 'package.xml'))
    package.validate()
    assert package.package_format == 3
    assert package.name == package_dir.name
    build_type = package.get_build_type()
    assert build_type in ('ament_cmake', 'ament_python')
    if build_type == 'ament_python':
        assert (package_dir / 'resource' / package.name).exists(), 'missing resource marker'
        assert (package_dir / 'setup.cfg').read_text().count('script_dir') == 1
        assert (package_dir / 'test').is_dir()


@pytest.mark.parametrize('package_dir', [p for p in PACKAGES if (p / 'setup.py').exists()],
                         ids=lambda p: p.name)
def test_python_imports_are_declared(package_dir):
    """Every ROS package a Python package imports is declared in its package.xml."""
    declared = {e.text for e in ET.parse(package_dir / 'package.xml').getroot()
                if e.tag.endswith('depend')}
    ros_packages = {p.name for p in PACKAGES} | {
        'rclpy', 'std_msgs', 'geometry_msgs', 'nav_msgs', 'sensor_msgs', 'diagnostic_msgs',
        'visualization_msgs', 'rosgraph_msgs', 'builtin_interfaces', 'std_srvs'}
    missing = set()
    for source in (package_dir / package_dir.name).rglob('*.py'):
        for line in source.read_text().splitlines():
            words = line.split()
            if len(words) >= 2 and words[0] in ('import', 'from'):
                top = words[1].split('.')[0]
                if top in ros_packages and top != package_dir.name and top not in declared:
                    missing.add(f'{top} (in {source.relative_to(ROOT)})')
    assert not missing, f'undeclared ROS dependencies: {sorted(missing)}'
