"""docs/ARCHITECTURE.md is complete: it names every module of every package and every
executable the packages install; and no class of the packages outgrows one idea."""

import ast
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGE = (ROOT / 'docs' / 'ARCHITECTURE.md').read_text()


def modules():
    for package in sorted((ROOT / 'src').glob('*/setup.py')):
        code = package.parent / package.parent.name
        for path in sorted(code.rglob('*.py')):
            if path.name != '__init__.py':
                yield path.relative_to(code)


def executables():
    for setup in sorted((ROOT / 'src').glob('*/setup.py')):
        yield from re.findall(r"'(\w+) = [\w.]+:main'", setup.read_text())


def test_every_module_is_named():
    missing = [str(m) for m in modules() if m.name not in PAGE]
    assert not missing, f'docs/ARCHITECTURE.md does not name {missing}'


def test_every_executable_is_named():
    names = list(executables())
    assert len(names) >= 19
    missing = [n for n in names if f'`{n}`' not in PAGE]
    assert not missing, f'docs/ARCHITECTURE.md does not name the executables {missing}'


def test_every_package_has_a_row():
    for cfg in sorted((ROOT / 'src').glob('*/package.xml')):
        assert f'| `{cfg.parent.name}` |' in PAGE, cfg.parent.name


MAX_CLASS_LINES = 200     # issue #29: a class over this holds more than one idea


def test_no_class_of_the_packages_is_over_200_lines():
    long = []
    for package in sorted((ROOT / 'src').glob('*/setup.py')):
        code = package.parent / package.parent.name
        for path in sorted(code.rglob('*.py')):
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ClassDef):
                    lines = node.end_lineno - node.lineno + 1
                    if lines > MAX_CLASS_LINES:
                        long.append(f'{path.relative_to(ROOT)}: {node.name} ({lines})')
    assert not long, f'classes over {MAX_CLASS_LINES} lines: {long}'
