"""Hosts on one machine: Linux network namespaces joined by a bridge, for multi-host tests.

    net = Topology('rln42', ['learner', 'actor1', 'actor2'])
    net.create()                      # root only (CAP_SYS_ADMIN); net.destroy() undoes it
    cmd = net.prefix('actor1') + ['agent_node', ...]   # runs "on" actor1
    net.link('actor1', up=False)      # pull actor1's cable; up=True plugs it back
    net.counters('actor1')            # {'rx_bytes': ..., 'tx_bytes': ...} of its link

Every host is a namespace `<tag>-<host>` with a loopback and one interface `eth0`
(10.<net>.0.<k>/24, a multicast route for DDS discovery), the other end of which is a
port named after the host on a bridge in the namespace `<tag>-switch`. Nothing is created
in the root namespace: no interface, no address, no route, so DDS traffic between the
hosts cannot touch the machine's own interfaces. Each host also gets its own hostname (a
UTS namespace per process started through `prefix`), as separate machines have.
"""

from __future__ import annotations

import json
import subprocess


class NetnsError(RuntimeError):
    pass


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    done = subprocess.run(['ip', *args], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise NetnsError(f"ip {' '.join(args)}: {done.stderr.strip() or done.returncode}")
    return done


def unavailable() -> str | None:
    """Why namespaces cannot be made here (the reason a test skips with), or None."""
    probe = 'rlnav-probe'
    try:
        done = _ip('netns', 'add', probe, check=False)
    except FileNotFoundError:
        return "no 'ip' command (iproute2 is not installed)"
    if done.returncode != 0:
        return f'cannot create a network namespace: {done.stderr.strip()} (needs root)'
    _ip('netns', 'del', probe, check=False)
    return None


class Topology:
    def __init__(self, tag: str, hosts, net: int = 231):
        if not 0 < net < 255 or len(hosts) > 250:
            raise ValueError('net must be in 1..254 and hosts at most 250')
        self.tag, self.hosts = tag, list(hosts)
        self.address = {h: f'10.{net}.0.{k + 1}' for k, h in enumerate(self.hosts)}
        self.switch = f'{tag}-switch'
        self.created = []

    def ns(self, host: str) -> str:
        return f'{self.tag}-{host}'

    def create(self):
        try:
            self._create()
        except Exception:
            self.destroy()
            raise

    def _create(self):
        _ip('netns', 'add', self.switch)
        self.created.append(self.switch)
        sw = ['-n', self.switch]
        _ip(*sw, 'link', 'set', 'lo', 'up')
        _ip(*sw, 'link', 'add', 'br0', 'type', 'bridge', 'mcast_snooping', '0')
        _ip(*sw, 'link', 'set', 'br0', 'up')
        for host in self.hosts:
            ns = self.ns(host)
            _ip('netns', 'add', ns)
            self.created.append(ns)
            _ip('-n', ns, 'link', 'set', 'lo', 'up')
            # made inside the switch namespace, one end moved straight into the host's
            _ip(*sw, 'link', 'add', host, 'type', 'veth', 'peer', 'name', 'eth0', 'netns', ns)
            _ip(*sw, 'link', 'set', host, 'master', 'br0')
            _ip(*sw, 'link', 'set', host, 'up')
            _ip('-n', ns, 'addr', 'add', f'{self.address[host]}/24', 'dev', 'eth0')
            _ip('-n', ns, 'link', 'set', 'eth0', 'up')
            _ip('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', 'eth0')

    def destroy(self):
        for ns in reversed(self.created):
            _ip('netns', 'del', ns, check=False)     # its interfaces go with it
        self.created = []

    def prefix(self, host: str) -> list[str]:
        """The command prefix that runs a program on `host` (its namespace and hostname)."""
        return ['ip', 'netns', 'exec', self.ns(host), 'unshare', '--uts', 'sh', '-c',
                'hostname "$0" && exec "$@"', host]

    def link(self, host: str, up: bool):
        """Plug (up) or pull (down) the cable of `host` at the switch."""
        _ip('-n', self.switch, 'link', 'set', host, 'up' if up else 'down')

    def counters(self, host: str) -> dict:
        """Bytes and packets through host's interface so far (its own view of eth0)."""
        done = _ip('-n', self.ns(host), '-j', '-s', 'link', 'show', 'dev', 'eth0')
        stats = json.loads(done.stdout)[0]['stats64']
        return {'rx_bytes': stats['rx']['bytes'], 'tx_bytes': stats['tx']['bytes'],
                'rx_packets': stats['rx']['packets'], 'tx_packets': stats['tx']['packets']}


def root_counters() -> dict:
    """{interface: rx + tx bytes} of the root namespace's interfaces."""
    done = _ip('-j', '-s', 'link', 'show')
    return {i['ifname']: i['stats64']['rx']['bytes'] + i['stats64']['tx']['bytes']
            for i in json.loads(done.stdout)}
