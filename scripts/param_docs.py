#!/usr/bin/env python3
"""docs/PARAMETERS.md from the nodes' parameter tables: each parameter is declared once (its
Param entry) and this page is generated from it. tests/test_param_docs.py fails when the
page differs from what this prints.

    python scripts/param_docs.py            # rewrite docs/PARAMETERS.md
    python scripts/param_docs.py --check    # exit 1 if it is out of date
"""

from __future__ import annotations

import argparse
import importlib
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGE = ROOT / 'docs' / 'PARAMETERS.md'

# (executable, package, module holding its PARAMS table, what it is)
NODES = [
    ('agent_node', 'rl_nav_agent', 'rl_nav_agent.nodes.agent_params',
     'acts with the policy, publishes transitions (config/agent.yaml)'),
    ('trainer_node', 'rl_nav_agent', 'rl_nav_agent.nodes.trainer_params',
     'learns from transitions, publishes weights (config/trainer.yaml)'),
    ('planner_node', 'rl_nav_agent', 'rl_nav_agent.nodes.planner_node',
     'a global plan from the map to the goal (config/planner.yaml)'),
    ('sim_node', 'rl_nav_sim', 'rl_nav_sim.nodes.sim_params',
     'the pymunk simulator (config/sim.yaml)'),
    ('kinematic_sim', 'rl_nav_sim', 'rl_nav_sim.nodes.kinematic_params',
     'the kinematic simulator (config/kinematic_sim.yaml)'),
    ('recorder_node', 'rl_nav_tools', 'rl_nav_tools.nodes.recorder_node',
     'records transitions and episode results to rosbag2 bags'),
    ('relay_node', 'rl_nav_tools', 'rl_nav_tools.nodes.relay_node',
     'republishes one message type from input to output'),
    ('viz_node', 'rl_nav_tools', 'rl_nav_tools.nodes.viz_node',
     'the Foxglove live view'),
]


def shown(value) -> str:
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, float):
        return f'{value:.6g}'
    if isinstance(value, (list, tuple)):
        return json.dumps(list(value))
    return json.dumps(value)


def limits(p) -> str:
    if p.choices:
        return ', '.join(repr(c) for c in p.choices)
    parts = []
    if p.low is not None:
        parts.append(f'>= {p.low:g}')
    if p.high is not None:
        parts.append(f'<= {p.high:g}')
    if p.length is not None:
        parts.append(f'{p.length} values')
    return ', '.join(parts)


def cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ')


def page() -> str:
    lines = ['# Parameters',
             '',
             'Every parameter of every rl_nav node, generated from the Param tables the nodes '
             'declare (`python scripts/param_docs.py`; `tests/test_param_docs.py` fails when '
             'this page is out of date). All are read-only ROS parameters with these '
             'descriptions; pass them with `--ros-args -p name:=value` or a params file.',
             '']
    for exe, package, module, what in NODES:
        table = importlib.import_module(module).PARAMS
        lines += [f'## `{exe}` ({package}): {what}', '',
                  f'{len(table)} parameters.', '',
                  '| parameter | default | limits | meaning |',
                  '| --- | --- | --- | --- |']
        lines += [f'| `{p.name}` | `{cell(shown(p.default))}` | {cell(limits(p))} | '
                  f'{cell(p.description)} |' for p in table]
        lines.append('')
    return '\n'.join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--check', action='store_true', help='exit 1 if the page is out of date')
    args = ap.parse_args()
    text = page()
    if args.check:
        if PAGE.read_text() != text:
            print(f'{PAGE} is out of date: run python scripts/param_docs.py', file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(text)
    print(f'wrote {PAGE}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
