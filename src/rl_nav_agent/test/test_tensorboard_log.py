"""TensorBoard scalars: the trainer's statistics rows and the demo's evaluations, read back
with TensorBoard's own event reader."""

import math

import pytest

from rl_nav_agent.training.tensorboard_log import TensorBoardLog, read_scalars, tag_of


def test_keys_are_grouped_as_cleanrl_and_sb3_users_expect():
    assert tag_of('success_rate') == 'charts/success_rate'
    assert tag_of('updates_per_second') == 'charts/updates_per_second'
    assert tag_of('critic_loss') == 'losses/critic_loss'
    assert tag_of('alpha') == 'losses/alpha'
    assert tag_of('q') == 'losses/q'
    assert tag_of('env_steps') is None and tag_of('wall_time') is None   # the x axis, time


def test_rows_and_evaluations_read_back_with_tensorboards_reader(tmp_path):
    log = TensorBoardLog(tmp_path / 'tb', '.trainer')
    log.write({'wall_time': 3.0, 'env_steps': 1000, 'success_rate': 0.25, 'critic_loss': 1.5,
               'alpha': 0.2, 'entropy': -1.0, 'q': 4.0, 'actor_loss': ''}, 1000)
    log.write({'success_rate': 0.5, 'critic_loss': math.nan, 'alpha': 0.1}, 2000)
    log.close()
    other = TensorBoardLog(tmp_path / 'tb', '.eval')   # a second writer, same folder
    other.write_eval({'success_rate': 0.9, 'collision_rate': 0.04, 'spl': 0.8,
                      'episodes': 100}, 'sim_node', 2000)
    other.close()
    scalars = read_scalars(tmp_path / 'tb')
    assert scalars['charts/success_rate'] == [(1000, 0.25), (2000, 0.5)]
    assert scalars['losses/critic_loss'] == [(1000, 1.5)]        # NaN is not written
    assert [v for _, v in scalars['losses/alpha']] == pytest.approx([0.2, 0.1])
    assert scalars['losses/q'] == [(1000, 4.0)]
    assert 'losses/actor_loss' not in scalars                     # empty cell: no point
    assert scalars['eval/sim_node/success_rate'] == [(2000, pytest.approx(0.9))]
    assert scalars['eval/sim_node/collision_rate'] == [(2000, pytest.approx(0.04))]
    assert 'eval/sim_node/episodes' not in scalars
    assert not any(tag.startswith(('wall_time', 'env_steps', 'charts/env_steps'))
                   for tag in scalars)
