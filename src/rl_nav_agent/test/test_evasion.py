"""core/evasion.py: a command that would meet a moving object is turned into one that keeps
clear of it and of the walls (backing off where nothing ahead does); everything else passes
unchanged."""

import numpy as np
import pytest
from test_motion import scan_of

from rl_nav_agent.core import evasion
from rl_nav_agent.core.episode import Episode
from rl_nav_agent.core.motion import track
from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_agent.core.task import TaskConfig, shielded_command

RADIUS, HORIZON, V, W = 0.2, 2.5, 0.5, 2.0
OPEN = [((-6, -6), (6, -6)), ((6, -6), (6, 6)), ((6, 6), (-6, 6)), ((-6, 6), (-6, -6))]


def tracked_disc(centre, velocity, radius=0.2, segments=OPEN, dt=0.2):
    """The scan and what track makes of a disc at centre moving at velocity (m/s), the
    robot still at the origin facing +x, against the scan dt earlier."""
    before = (centre[0] - velocity[0] * dt, centre[1] - velocity[1] * dt)
    scan = scan_of((0, 0, 0), segments, discs=[(centre, radius)])
    old = scan_of((0, 0, 0), segments, discs=[(before, radius)])
    return scan, track(scan, old, (0, 0, 0), (0, 0, 0), dt)


def closest_approach(command, centre, velocity, radius=0.2):
    x, y, t = evasion.rollout(np.array([command], float), HORIZON)
    mx, my = centre[0] + velocity[0] * t, centre[1] + velocity[1] * t
    return float((np.hypot(x[0] - mx, y[0] - my) - RADIUS - radius).min())


def test_a_disc_coming_head_on_is_avoided():
    centre, velocity = (1.6, 0.0), (-0.4, 0.0)
    scan, tracked = tracked_disc(centre, velocity)
    assert tracked.found.sum() == 1
    # to within 0.15 m/s: a beam more or less on the disc moves its centre by ~1 cm
    assert tracked.velocities[tracked.found][0] == pytest.approx(velocity, abs=0.15)
    assert closest_approach((V, 0.0), centre, velocity) < 0        # straight on: a crash
    v, w, changed = evasion.evade(V, 0.0, tracked, scan, RADIUS, HORIZON, V, W)
    assert changed and (v, w) != (V, 0.0)
    # MARGIN kept from the disc as tracked, and clear of it as it truly moves
    seen = tracked.velocities[tracked.found][0]
    assert closest_approach((v, w), tracked.centres[tracked.found][0], seen,
                            tracked.radii[tracked.found][0]) >= evasion.MARGIN
    assert closest_approach((v, w), centre, velocity) > 0.1


def test_a_disc_from_behind_moves_a_stopped_robot_out_of_its_way():
    # standing still is what gets a robot struck among movers that do not give way
    centre, velocity = (-1.2, 0.0), (0.5, 0.0)
    scan, tracked = tracked_disc(centre, velocity)
    assert closest_approach((0.0, 0.0), centre, velocity) < 0
    v, w, changed = evasion.evade(0.0, 0.0, tracked, scan, RADIUS, HORIZON, V, W)
    assert changed and v > 0
    assert closest_approach((v, w), centre, velocity) > closest_approach(
        (0.0, 0.0), centre, velocity) + 0.2


@pytest.mark.parametrize('centre, velocity', [
    ((1.6, 0.0), (0.0, 0.0)),        # still: the policy's own business
    ((1.6, 0.0), (0.1, 0.0)),        # slower than MOVING: a centroid's jitter
    ((0.0, 2.5), (0.4, 0.0)),        # moving, but never near the robot's path
])
def test_what_does_not_threaten_leaves_the_command_alone(centre, velocity):
    scan, tracked = tracked_disc(centre, velocity)
    assert evasion.evade(V, 0.3, tracked, scan, RADIUS, HORIZON, V, W) == (V, 0.3, False)


def test_off_and_nothing_tracked_leave_the_command_alone():
    scan, tracked = tracked_disc((1.6, 0.0), (-0.4, 0.0))
    assert evasion.evade(V, 0.0, tracked, scan, RADIUS, 0.0, V, W) == (V, 0.0, False)
    assert evasion.evade(V, 0.0, None, scan, RADIUS, HORIZON, V, W) == (V, 0.0, False)
    # the first scan of an episode: nothing to match against
    first = track(scan, scan, (0, 0, 0), (0, 0, 0), 0.0)
    assert not first.found.any()
    assert evasion.evade(V, 0.0, first, scan, RADIUS, HORIZON, V, W) == (V, 0.0, False)


def test_the_way_out_keeps_clear_of_the_walls():
    # a disc comes head on in a corridor 1.2 m wide: swerving left or right would
    # touch a wall within a second, so the fan's choice keeps off both
    corridor = [((-3, -0.6), (4, -0.6)), ((-3, 0.6), (4, 0.6)), ((4, -0.6), (4, 0.6))]
    centre, velocity = (1.8, 0.0), (-0.3, 0.0)
    scan, tracked = tracked_disc(centre, velocity, segments=corridor)
    v, w, changed = evasion.evade(V, 0.0, tracked, scan, RADIUS, HORIZON, V, W)
    assert changed
    x, y, t = evasion.rollout(np.array([(v, w)]), evasion.STATIC_HORIZON)
    assert np.abs(y).max() <= 0.6 - RADIUS - evasion.WALL_MARGIN + 1e-9


def test_a_disc_crossing_close_ahead_in_a_corridor_is_backed_away_from():
    # 0.9 m between the walls, a disc 1.2 m ahead at 0.5 m/s: standing still it strikes
    # the robot, turning aside meets a wall; backing off keeps clear of both
    corridor = [((-3, -0.45), (4, -0.45)), ((-3, 0.45), (4, 0.45)), ((4, -0.45), (4, 0.45))]
    centre, velocity = (1.2, 0.0), (-0.5, 0.0)
    scan, tracked = tracked_disc(centre, velocity, segments=corridor)
    assert closest_approach((0.0, 0.0), centre, velocity) < 0
    v, w, changed = evasion.evade(V, 0.0, tracked, scan, RADIUS, HORIZON, V, W)
    assert changed and -evasion.REVERSE_SHARE * V - 1e-9 <= v < 0
    assert closest_approach((v, w), centre, velocity) > 0.1
    x, y, t = evasion.rollout(np.array([(v, w)]), evasion.STATIC_HORIZON)
    assert np.abs(y).max() <= 0.45 - RADIUS - evasion.WALL_MARGIN + 1e-9


def test_the_task_applies_it_when_on_and_the_episode_tracks_without_motion_inputs():
    scan, tracked = tracked_disc((1.6, 0.0), (-0.4, 0.0))
    ahead = [1.0, 0.0]                                   # full speed straight on
    assert shielded_command(TaskConfig(), ahead, None, tracked, scan) == (V, 0.0)
    on = TaskConfig(evasion_horizon=HORIZON)
    assert shielded_command(on, ahead, None, tracked, scan) != (V, 0.0)
    assert shielded_command(on, ahead, None, None, None) == (V, 0.0)
    with pytest.raises(ValueError, match='evasion_horizon'):
        TaskConfig(evasion_horizon=-1.0)
    # the episode follows objects for evasion with the observation's motion inputs off:
    # the observation (and so the policy's layout) is unchanged
    cfg = ObservationConfig(passage_radius=0)
    episode = Episode(cfg, on)
    episode.start(0, (3.0, 0.0), 0)
    obs = [episode.observe(scan_of((0, 0, 0), OPEN, discs=[((1.6 - 0.04 * k, 0.0), 0.2)]),
                           (0.0, 0.0, 0.0), k * 100_000_000)[0] for k in range(3)]
    assert obs[-1].size == cfg.dim
    assert episode.tracked.found.sum() == 1
    assert episode.tracked.velocities[episode.tracked.found][0] == pytest.approx(
        (-0.4, 0.0), abs=0.15)
    assert Episode(cfg, TaskConfig()).tracked is None


def test_a_surface_that_shows_more_of_itself_is_not_taken_for_a_mover():
    # a box's face coming into view (or out of the shadow of another) moves the centre of
    # what the scan sees of it, as a mover's would: its chord gives it away
    old = scan_of((0, 0, 0), OPEN + [((1.5, -0.15), (1.5, 0.15))])
    now = scan_of((0, 0, 0), OPEN + [((1.5, -0.15), (1.5, 0.35))])
    tracked = track(now, old, (0, 0, 0), (0, 0, 0), 0.2)
    assert tracked.found.sum() == 1
    i = int(np.flatnonzero(tracked.found)[0])
    assert np.hypot(*tracked.velocities[i]) > 0.3 and tracked.grown[i] > evasion.SAME_SIZE
    assert not len(evasion.moving(tracked)[0])
    assert evasion.evade(V, 0.0, tracked, now, RADIUS, HORIZON, V, W) == (V, 0.0, False)
