#!/usr/bin/env python3
"""Repair the include paths baked into the ROS wheels' exported CMake targets.

The ros-jazzy-* wheels were built in a manylinux container; their exported targets
(<prefix>/share/*/cmake/*.cmake) name that container's Python and numpy include
directories (/opt/python/cp3XX-cp3XX/...). CMake refuses an imported target whose include
path does not exist, so rosidl_generate_interfaces fails. This rewrites both paths to the
running interpreter's own. Idempotent; run after every pip install into the prefix.
"""

import pathlib
import re
import sys
import sysconfig

import numpy

BUILD_PREFIX = r'/opt/python/cp3\d+-cp3\d+'
PY_INCLUDE = re.compile(BUILD_PREFIX + r'/include/python3\.\d+')
NP_INCLUDE = re.compile(BUILD_PREFIX + r'/lib/python3\.\d+/site-packages/numpy/_core/include')


def repair(prefix: pathlib.Path) -> int:
    """Rewrite the files under prefix/share; return how many were changed."""
    py_include = sysconfig.get_paths()['include']
    np_include = numpy.get_include()
    changed = 0
    for path in sorted(prefix.glob('share/*/cmake/*.cmake')):
        text = path.read_text()
        new = NP_INCLUDE.sub(np_include, text)
        new = PY_INCLUDE.sub(py_include, new)
        if new != text:
            path.write_text(new)
            changed += 1
    return changed


def main() -> int:
    prefix = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else sys.prefix)
    if not (prefix / 'share').is_dir():
        print(f'fix_cmake_include_paths: {prefix}/share does not exist', file=sys.stderr)
        return 1
    changed = repair(prefix)
    print(f'fix_cmake_include_paths: rewrote {changed} CMake file(s) under {prefix}/share')
    return 0


if __name__ == '__main__':
    sys.exit(main())
