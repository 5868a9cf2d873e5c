"""One source per parameter: docs/PARAMETERS.md is generated from the nodes' Param tables,
and the trainer's LearnerConfig takes its fields from the parameters of the same names."""

import dataclasses
import importlib.util
import pathlib

from rl_nav_agent.nodes import trainer_params
from rl_nav_agent.training.learner import LearnerConfig
from rl_nav_common.param_table import defaults

ROOT = pathlib.Path(__file__).resolve().parents[1]


def load_script():
    spec = importlib.util.spec_from_file_location('param_docs', ROOT / 'scripts' / 'param_docs.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_parameter_page_is_what_the_tables_generate():
    script = load_script()
    assert script.PAGE.read_text() == script.page(), \
        'docs/PARAMETERS.md is out of date: run python scripts/param_docs.py'


def test_the_page_would_notice_a_changed_description(monkeypatch):
    """The check can fail: a description edited in a table changes the page."""
    script = load_script()
    before = script.page()
    from rl_nav_agent.nodes import agent_params
    first = agent_params.PARAMS[0]
    monkeypatch.setattr(agent_params, 'PARAMS', [
        dataclasses.replace(first, description='changed'), *agent_params.PARAMS[1:]])
    assert script.page() != before


def test_every_learner_field_is_a_trainer_parameter_of_the_same_name():
    names = {p.name for p in trainer_params.PARAMS}
    fields = {f.name for f in dataclasses.fields(LearnerConfig)}
    assert fields <= names, fields - names


def test_a_parameter_value_reaches_the_learner_config_by_its_name():
    values = defaults(trainer_params.PARAMS)
    for name, value in (('learning_rate', 1e-3), ('n_step', 3), ('q_updates', 50),
                        ('demo_fraction', 0.25), ('hidden', [64, 32])):
        cfg = trainer_params.learner_config({**values, name: value})
        got = getattr(cfg, name)
        assert (list(got) if name == 'hidden' else got) == value, name
    assert trainer_params.learner_config({**values, 'her': True}).her is True
