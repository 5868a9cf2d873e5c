"""config/agent.yaml and config/trainer.yaml carry exactly the nodes' defaults."""

import pathlib

import pytest
import yaml

from rl_nav_agent.agent_node import PARAMS as AGENT
from rl_nav_agent.trainer_node import PARAMS as TRAINER

CONFIG = pathlib.Path(__file__).resolve().parents[2] / 'src' / 'rl_nav_agent' / 'config'


@pytest.mark.parametrize('name,table', [('agent.yaml', AGENT), ('trainer.yaml', TRAINER)])
def test_config_file_matches_the_parameter_table(name, table):
    values = yaml.safe_load((CONFIG / name).read_text())['/**']['ros__parameters']
    assert values == {n: d for n, d, _ in table}
    assert all(desc for _, _, desc in table)
