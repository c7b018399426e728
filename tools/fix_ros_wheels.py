"""Apply, inside a venv, the wheel fix of docs/install.md#the-ros-2-jazzy-wheels-and-their-fixes.

The Jazzy wheels were built in a manylinux image: their exported CMake targets name
``/opt/python/cp311-cp311/include/python3.11`` and that image's numpy include directory,
which do not exist here. CMake then refuses to generate. This rewrites those paths, in files
under ``<venv>/share`` only, to this interpreter's include directory and numpy's.
Idempotent: a second run finds nothing to rewrite.
"""

import pathlib
import re
import sys
import sysconfig

import numpy


def main(venv: str) -> int:
    """Rewrite build-machine paths in the venv's exported CMake files; return 0 on success."""
    share = pathlib.Path(venv) / 'share'
    include_dir = sysconfig.get_paths()['include']
    numpy_include = numpy.get_include()
    pattern_numpy = re.compile(
        r'/opt/python/cp311-cp311/lib/python3\.11/site-packages/numpy/(_core|core)/include')
    pattern_python = re.compile(r'/opt/python/cp311-cp311/include/python3\.11')
    changed = 0
    for path in share.rglob('*.cmake'):
        text = path.read_text(errors='surrogateescape')
        if '/opt/python/' not in text:
            continue
        new = pattern_numpy.sub(numpy_include, text)
        new = pattern_python.sub(include_dir, new)
        if new != text:
            path.write_text(new, errors='surrogateescape')
            changed += 1
    print(f'[fix_ros_wheels] rewrote build-machine paths in {changed} CMake files',
          file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1]))
