"""config/agent.yaml and config/trainer.yaml carry exactly the nodes' defaults."""

import pathlib

import pytest
import yaml

from rl_nav_agent.nodes.agent_node import PARAMS as AGENT
from rl_nav_agent.nodes.trainer_node import PARAMS as TRAINER

CONFIG = pathlib.Path(__file__).resolve().parents[2] / 'src' / 'rl_nav_agent' / 'config'


@pytest.mark.parametrize('name,table', [('agent.yaml', AGENT), ('trainer.yaml', TRAINER)])
def test_config_file_matches_the_parameter_table(name, table):
    values = yaml.safe_load((CONFIG / name).read_text())['/**']['ros__parameters']
    assert values == {p.name: p.default for p in table}
    assert all(p.description for p in table)
