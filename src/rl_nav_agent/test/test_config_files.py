"""config/agent.yaml, trainer.yaml and planner.yaml carry exactly the nodes' defaults."""

import pathlib

import pytest
import yaml

from rl_nav_agent.nodes.agent_node import PARAMS as AGENT
from rl_nav_agent.nodes.planner_node import PARAMS as PLANNER
from rl_nav_agent.nodes.trainer_node import PARAMS as TRAINER

CONFIG = pathlib.Path(__file__).resolve().parents[1] / 'config'


@pytest.mark.parametrize('name,table', [('agent.yaml', AGENT), ('trainer.yaml', TRAINER),
                                        ('planner.yaml', PLANNER)])
def test_config_file_matches_the_parameter_table(name, table):
    values = yaml.safe_load((CONFIG / name).read_text())['/**']['ros__parameters']
    assert values == {p.name: p.default for p in table}
    assert all(p.description for p in table)
