"""Many actor hosts and one learner host over DDS, as Linux network namespaces on this
machine (rl_nav_harness/multihost.py, netns.py): the real executables, ordinary discovery,
and the faults a network has. Skips, saying why, only where namespaces cannot be made."""

import os
import time

import pytest
from rosharness import wait_for

from rl_nav_agent.core.observation import ObservationConfig
from rl_nav_msgs.msg import EpisodeResult
from rl_nav_tools.learning.demonstrations import expert_transitions, write_bag
from rl_nav_harness.multihost import Cluster, wait_until
from rl_nav_harness.netns import root_counters, unavailable

pytestmark = [pytest.mark.ros, pytest.mark.alone]
WHY = unavailable()
GOAL = EpisodeResult.OUTCOME_GOAL_REACHED


def success(rows) -> float:
    return sum(r['outcome'] == GOAL for r in rows) / max(len(rows), 1)


def mean_return(rows) -> float:
    return sum(r['ret'] for r in rows) / max(len(rows), 1)


def results_of(cluster, host: str, seen_on: str = 'learner'):
    return [r for r in cluster.records(seen_on, 'episode_results')
            if r['robot'].startswith(f'/{host}')]


@pytest.mark.skipif(WHY is not None, reason=f'network namespaces: {WHY}')
def test_actor_hosts_train_one_learner_host_through_link_faults(tmp_path, ros_probe):
    bag = tmp_path / 'demos'
    # an open room with near goals: the skill to learn in a minute on the shared cores
    write_bag(bag, expert_transitions(40, 1000, 0.1, 'empty_room'),
              layout=ObservationConfig().layout)
    cluster = Cluster(
        tmp_path / 'cluster', actors=2, domain=int(os.environ['ROS_DOMAIN_ID']),
        trainer_params=['-p', 'learning_starts:=500', '-p', 'stats_period:=1.0',
                        '-p', f'demonstration_bags:=[{bag}]', '-p', 'publish_every:=100'],
        agent_params=['-p', 'transition_queue_depth:=5'],
        sim_params=['-p', 'world:=empty_room', '-p', 'max_start_goal_distance:=3.0'])
    root_before = root_counters()
    t0 = time.monotonic()

    def phase(name):
        print(f'[{time.monotonic() - t0:5.1f} s] {name}', flush=True)
    try:
        cluster.start(late_joiners=1)
        # 1. both actor hosts' transitions reach the learner and are counted per host
        wait_until(lambda: all(cluster.per_publisher().get(h, (0, 0))[0] > 1000
                               for h in cluster.actors), 90.0,
                   '1000 transitions from each actor host')
        phase('both actor hosts counted')
        # the latched weights reach every actor host, and a host that joins late (one that
        # finds the learner through ROS_STATIC_PEERS rather than multicast discovery)
        # DDS stays inside the namespaces: this process, on LOCALHOST in the root namespace
        # and on the same ROS domain, discovers none of the run's nodes
        assert not {'trainer', 'actor1_agent', 'topic_probe'} & set(
            ros_probe.node.get_node_names())
        cluster.start_actor('actor3', seed=2, static=True)   # ROS_STATIC_PEERS, no SUBNET
        late = wait_until(lambda: cluster.records('actor3', 'policy_weights'), 30.0,
                          'the latched weights on the late actor host')
        assert late[0]['version'] >= 1
        wait_until(lambda: any(r['policy_version'] >= late[0]['version']
                               for r in results_of(cluster, 'actor3')), 60.0,
                   "the late host's episodes acted with them")

        phase('late joiner acting')
        # 2. an actor host's cable pulled and plugged back: the gap is counted, it resumes
        lost_before = cluster.per_publisher()
        before = lost_before['actor2']
        cluster.net.link('actor2', up=False)
        time.sleep(4.0)         # hundreds of transitions: far more than its queue of 5 keeps
        cluster.net.link('actor2', up=True)
        # the trainer takes transitions seconds behind their arrival (up to max_intake_lag),
        # so its counts run on after the cut; the gap shows with actor2's first message after
        # the link is back, and the count goes on from there
        wait_until(lambda: cluster.per_publisher()['actor2'][1] > before[1], 60.0,
                   "the gap in actor2's sequence counted after its link came back")
        resumed = cluster.per_publisher()['actor2'][0]
        wait_until(lambda: cluster.per_publisher()['actor2'][0] > resumed + 300, 60.0,
                   'actor2 counted again after its link came back')
        after = cluster.per_publisher()
        assert after['actor1'][1] == lost_before['actor1'][1], after   # nobody else lost

        phase('actor2 gap counted')
        # 3. the learner's cable: actors go on with the last policy, updates resume after
        stats = cluster.last_stats()
        cluster.net.link('learner', up=False)
        cut = time.time()

        def ended_during_cut(host):
            return [r for r in cluster.records(host, 'episode_results')
                    if r['robot'].startswith(f'/{host}') and r['wall'] > cut + 1.0]
        # the cut lasts until every actor host, seen on itself, has ended an episode (an
        # untrained policy in a slow session times out rather than reaching its goal), and
        # at least 5 s: the probes write a host's clock once a wall second
        wait_until(lambda: time.time() > cut + 5.0
                   and all(ended_during_cut(h) for h in cluster.actors), 90.0,
                   'an episode ended on every actor host during the cut')
        cut_s = time.time() - cut
        # the weights each host held through the cut, read once the cut is in place: a
        # message in flight as the link went down may reach the host (and its probe's file)
        # after the moment the cut began, but nothing sent later crosses it
        versions = {}
        for host in cluster.actors:
            weights = cluster.records(host, 'policy_weights')
            crossed = [r for r in weights if r['wall'] > cut + 1.0]
            assert not crossed, (host, crossed)
            versions[host] = weights[-1]['version']
            clock = [(r['wall'], r['sim_s']) for r in cluster.records(host, 'clock')
                     if r['wall'] > cut]
            # lockstep went on, faster than real time (sim s against the same rows' wall s)
            assert len(clock) >= 3, (host, cut_s, clock)
            sim_s, wall_s = clock[-1][1] - clock[0][1], clock[-1][0] - clock[0][0]
            assert sim_s > 1.5 * wall_s, (host, cut_s, clock)
            phase(f'{host} stepped {sim_s:.0f} sim s in {wall_s:.0f} wall s of the cut')
            during = ended_during_cut(host)
            assert all(r['policy_version'] <= versions[host] for r in during), during
        cluster.net.link('learner', up=True)
        wait_until(lambda: cluster.last_stats()['gradient_steps'] > stats['gradient_steps']
                   + 200, 60.0, 'updates after the learner came back')
        for host in cluster.actors:
            wait_until(lambda: cluster.records(host, 'policy_weights')[-1]['version']
                       > versions[host], 60.0, f'newer weights on {host}')

        phase('learner back')
        # 4. a second trainer on the same domain: warned about by both, refused by agents
        cluster.start_trainer('trainer_b', params=[
            '-p', 'hidden:=[16]', '-p', 'learning_starts:=10', '-p', 'publish_every:=5'])
        wait_for(lambda: 'refused policy weights' in cluster.log('actor1_agent'), 60.0,
                 message='the agent refusing the second trainer')
        wait_for(lambda: 'another trainer is running' in cluster.log('trainer'), 30.0,
                 message='the first trainer warning about the second')
        first = cluster.records('actor1', 'policy_weights')[0]['trainer_id']
        taken = {r['policy_version'] for r in results_of(cluster, 'actor1', 'actor1')[-5:]}
        assert max(taken) >= versions['actor1'], taken        # still the first trainer's
        assert cluster.launcher.stop('trainer_b') == 0

        phase('second trainer refused')
        # training improved, with transitions from every actor host
        per = cluster.per_publisher()
        assert set(per) == {'actor1', 'actor2', 'actor3'} and all(n > 0 for n, _ in per.values())
        # the late window: 40 episodes all acted with the first trainer's weights at least
        # as new as those the hosts hold now (none from before or during the cuts above)
        newest = min(max(r['version'] for r in cluster.records(h, 'policy_weights')
                         if r['trainer_id'] == first) for h in cluster.actors)
        wait_until(lambda: sum(r['policy_version'] >= newest for r in cluster.records(
            'learner', 'episode_results')) >= 40, 120.0, '40 episodes with the newest weights')
        rows = cluster.records('learner', 'episode_results')
        early = rows[:40]
        late = [r for r in rows if r['policy_version'] >= newest][-40:]
        print(f'{len(rows)} episodes: success {success(early):.2f} -> {success(late):.2f}, '
              f'mean return {mean_return(early):.2f} -> {mean_return(late):.2f}')
        assert success(late) >= success(early) and \
            mean_return(late) > mean_return(early) + 2.0, (len(rows), early, late)
        assert first.startswith('learner/')
        links = sum(c['rx_bytes'] + c['tx_bytes'] for c in (
            cluster.net.counters(h) for h in ['learner', *cluster.actors, 'actor3']))
    finally:
        codes = cluster.stop()
        root_after, ran = root_counters(), time.monotonic() - t0
    failed = {name: code for name, code in codes.items() if code != 0}
    assert not failed, (failed, {name: cluster.log(name)[-1500:] for name in failed})
    # The root namespace's interfaces carried nothing of what the links did: no more than
    # this process's own LOCALHOST discovery on lo, measured now that the hosts are gone.
    time.sleep(3.0)
    idle = root_counters()
    root = {i: root_after.get(i, 0) - b for i, b in root_before.items()}
    idle_lo_per_s = (idle.get('lo', 0) - root_after.get('lo', 0)) / 3.0
    print(f'links {links} bytes; root namespace during the run {root} in {ran:.0f} s, '
          f'idle lo {idle_lo_per_s:.0f} bytes/s')
    assert links > 5_000_000
    assert root.get('lo', 0) < 2.0 * idle_lo_per_s * ran + 500_000, (root, idle_lo_per_s)
    assert sum(v for i, v in root.items() if i != 'lo') < 0.01 * links, root
