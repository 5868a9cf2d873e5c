"""What moves, per sector: closing speeds from two scans and the odometry between them.

The previous scan is turned into a surface (a polyline through its consecutive returns,
broken where the range jumps) and moved into the current robot frame by the odometry (what
the robot itself drove and turned). Each current beam is cast against that surface: the
difference of the two ranges along the beam, over the time between the scans, is how fast
what the beam sees came closer. A still world reads about 0 however the robot moves (the
beams of two scans hit a surface in different places, so comparing points or min-pooled
sectors directly would read the spacing of the beams as motion); an obstacle coming closer
reads negative, one moving away positive. A beam that meets nothing of the previous
surface (a wall the robot just came round, nothing in range) is unknown: it reads 0.

Each sector takes the mean speed of its nearest surface's beams (noise in the ranges
averages out), divided by a scale and clipped to [-1, 1]. The episode compares each scan
with the one two steps before it (core/episode.py), which halves the noise again.

A beam's range shows only motion along it: a disc crossing the robot's path reads nearly
still until it is close. Lateral speeds follow objects instead: each scan's small surfaces
(runs of joined returns no wider than SMALL: discs, poles, people; walls are wider) are
cut out, their centres matched between the two scans (the older moved into the current
frame by odometry), and the centre's shift over the time between them is the object's
velocity; each sector reads the part across its nearest return's beam. The followed
objects themselves (track: centres, velocities, sizes) are what evasion rolls the robot's
command out against (core/evasion.py). Pure NumPy: the agent runs it without torch.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from rl_nav_agent.core.observation import beam_sectors

MAX_SPAN = 4            # beams one surface segment may cover (longer ones are grazing)
EDGE = 2                # beams next to a break in the current scan are unknown
MAX_SPEED = 2.0         # m/s: a beam that reads faster saw another surface, unknown
NEAR = 0.25             # m: a sector's nearest surface, beyond its nearest return


def valid(r: np.ndarray, range_min: float, range_max: float) -> np.ndarray:
    """Which returns are ranges at all: finite, at least range_min and, where range_max is
    > 0, at most range_max (as core/observation.py reads a scan)."""
    with np.errstate(invalid='ignore'):
        ok = np.isfinite(r) & (r >= range_min)
        return ok & (r <= range_max) if range_max > 0 else ok


def joined(r: np.ndarray, ok: np.ndarray, increment: float) -> np.ndarray:
    """Whether consecutive returns lie on one surface (n - 1 entries): both valid and the
    range jumps by less than 5 cm + the spacing of the beams there."""
    return (ok[:-1] & ok[1:]
            & (np.abs(np.diff(r)) < 0.05 + np.minimum(r[:-1], r[1:]) * abs(increment)))


@functools.lru_cache(maxsize=16)
def beam_directions(n: int, angle_min: float, angle_increment: float):
    """(angles, cos, sin) of a scan's n beams."""
    angles = angle_min + np.arange(n) * angle_increment
    return angles, np.cos(angles), np.sin(angles)


def in_frame(r: np.ndarray, c: np.ndarray, s: np.ndarray, pose_from, pose_to):
    """(x, y, sensor) of returns r along beams (cos c, sin s) of a scan taken at pose_from,
    in pose_to's frame: turned by the change of heading, then shifted; sensor = where
    pose_from's sensor lies in that frame."""
    turn = pose_from[2] - pose_to[2]
    ct, st = math.cos(turn), math.sin(turn)
    c1, s1 = math.cos(pose_to[2]), math.sin(pose_to[2])
    dx, dy = pose_from[0] - pose_to[0], pose_from[1] - pose_to[1]
    tx, ty = c1 * dx + s1 * dy, -s1 * dx + c1 * dy
    return r * (ct * c - st * s) + tx, r * (st * c + ct * s) + ty, (tx, ty)


def surface_ranges(ranges, angle_min: float, angle_increment: float, range_min: float,
                   range_max: float, pose_from, pose_to, out_n: int, out_angle_min: float,
                   out_increment: float) -> np.ndarray:
    """Range along each beam of a scan taken at pose_to (out_n beams from out_angle_min,
    out_increment apart) to the surface a scan taken at pose_from saw; NaN where a beam
    meets none of it. Consecutive returns are joined where they lie on one surface."""
    r = np.asarray(ranges, np.float64)
    ok = valid(r, range_min, range_max)
    with np.errstate(invalid='ignore'):
        j = np.flatnonzero(joined(r, ok, angle_increment))
    out = np.full(out_n, np.nan)
    if not j.size:
        return out
    _, c, s = beam_directions(r.size, float(angle_min), float(angle_increment))
    r = np.where(ok, r, 0.0)
    x, y, _ = in_frame(r, c, s, pose_from, pose_to)
    k = (np.arctan2(y, x) - out_angle_min) / out_increment       # as beam indices
    full = abs(out_n * out_increment) >= 2 * math.pi - 1e-9
    ka, kb = k[j], k[j + 1]
    if full:                                     # the segment's short way round
        ka = ka % out_n
        kb = ka + (kb - ka + out_n / 2) % out_n - out_n / 2
    lo, hi = np.minimum(ka, kb), np.maximum(ka, kb)
    short = hi - lo <= MAX_SPAN
    j, lo, hi = j[short], lo[short], hi[short]
    beams = np.ceil(lo)[:, None] + np.arange(MAX_SPAN + 1)[None, :]     # (segments, span)
    covered = beams <= hi[:, None]
    seg = np.broadcast_to(j[:, None], beams.shape)[covered]
    beam = beams[covered].astype(np.int64)
    if full:
        beam %= out_n
    inside = (beam >= 0) & (beam < out_n)
    seg, beam = seg[inside], beam[inside]
    _, uc, us = beam_directions(out_n, float(out_angle_min), float(out_increment))
    ux, uy = uc[beam], us[beam]
    sx, sy = x[seg], y[seg]
    ex, ey = x[seg + 1] - sx, y[seg + 1] - sy
    # the beam u t meets the segment s + e q where t = (s x e) / (u x e)
    den = ux * ey - uy * ex
    good = np.abs(den) > 1e-12
    t = (sx * ey - sy * ex)[good] / den[good]
    beam = beam[good]
    ahead = t > 0
    best = np.full(out_n, np.inf)
    np.minimum.at(best, beam[ahead], t[ahead])
    out[np.isfinite(best)] = best[np.isfinite(best)]
    return out


def closing_speeds(scan: dict, previous: dict, previous_pose, pose, dt: float, sectors: int,
                   fov: float, max_range: float, scale: float) -> np.ndarray:
    """Per sector (the observation's: fov centred ahead), the rate its nearest surface came
    closer since the previous scan, m/s (negative = closer; the mean over the sector's
    beams within NEAR of its nearest return), divided by scale and clipped to [-1, 1]; 0
    where no beam is known or dt is not > 0. scan, previous: LaserScan fields (ranges,
    angle_min, angle_increment, range_min, range_max)."""
    out = np.zeros(sectors)
    r = np.asarray(scan['ranges'], np.float64)
    if not dt > 0 or r.size < 2 * EDGE + 1:     # too few beams for any to be interior
        return out
    before = surface_ranges(previous['ranges'], previous['angle_min'],
                            previous['angle_increment'], previous['range_min'],
                            previous['range_max'], previous_pose, pose, r.size,
                            scan['angle_min'], scan['angle_increment'])
    limit = min(scan['range_max'], max_range) if scan['range_max'] > 0 else max_range
    ok = valid(r, scan['range_min'], limit)
    with np.errstate(invalid='ignore'):
        link = joined(r, ok, scan['angle_increment'])
        speed = (r - before) / dt
    # interior: joined to its EDGE neighbours on both sides (a silhouette edge moves
    # across the beams as the robot passes it, which reads as motion)
    interior = ok.copy()
    for o in range(EDGE):
        left = np.concatenate([np.zeros(o + 1, bool), link[:link.size - o]])
        right = np.concatenate([link[o:], np.zeros(o + 1, bool)])
        interior &= left & right
    known = interior & np.isfinite(speed) & (np.abs(speed) <= MAX_SPEED)
    angles, _, _ = beam_directions(r.size, float(scan['angle_min']),
                                   float(scan['angle_increment']))
    idx, inside = beam_sectors(angles, sectors, fov)
    known &= inside
    # the nearest surface in each sector: its known beams within NEAR of the nearest one,
    # averaged (a lidar's range noise, over the 0.1 s between scans, is a fraction of a
    # m/s on each beam; the mean of a surface's beams is a few times steadier)
    idx, r_known, v_known = idx[known], r[known], speed[known]
    nearest = np.full(sectors, np.inf)
    np.minimum.at(nearest, idx, r_known)
    near = r_known <= nearest[idx] + NEAR
    count = np.bincount(idx[near], minlength=sectors)
    total = np.bincount(idx[near], weights=v_known[near], minlength=sectors)
    out = np.divide(total, count, out=out, where=count > 0)
    return np.clip(out / scale, -1.0, 1.0)


SMALL = 0.8             # m: a surface no wider than this is an object that may move
MATCH = 0.35            # m: the farthest an object's centre is looked for in the old scan
MAX_LATERAL = 1.5       # m/s: an object that seems faster was matched with another one
OCCLUDED = 0.05         # m: a return this much nearer next to a surface's end hides part of it


def objects(ranges, angle_min: float, angle_increment: float, range_min: float,
            range_max: float, pose_from, pose_to):
    """The small surfaces of a scan (runs of joined returns no wider than SMALL, not partly
    hidden behind a nearer one) as
    (centres (k, 2) in pose_to's frame, the run each beam belongs to or -1, half chords
    (k,) m): each centre the run's centroid pushed away from the sensor by pi/4 of half
    its chord, where a disc's centre lies behind the arc the sensor sees of it."""
    r = np.asarray(ranges, np.float64)
    ok = valid(r, range_min, range_max)
    run = np.full(r.size, -1)
    if not ok.any():
        return np.zeros((0, 2)), run, np.zeros(0)
    with np.errstate(invalid='ignore'):
        link = joined(r, ok, angle_increment)
    start = ok & np.concatenate([[True], ~link])            # a valid beam not joined back
    end = ok & np.concatenate([~link, [True]])              # nor joined on: runs are contiguous
    ids = np.cumsum(start) - 1
    _, c, s = beam_directions(r.size, float(angle_min), float(angle_increment))
    x, y, (tx, ty) = in_frame(np.where(ok, r, 0.0), c, s, pose_from, pose_to)
    k = int(ids[ok].max()) + 1
    b = ids[ok]
    n = np.bincount(b, minlength=k)
    cx = np.bincount(b, weights=x[ok], minlength=k) / n
    cy = np.bincount(b, weights=y[ok], minlength=k) / n
    first, last = np.flatnonzero(start), np.flatnonzero(end)
    chord = np.hypot(x[last] - x[first], y[last] - y[first])
    # partly hidden: a nearer return just beyond either end (what is in front of it hides
    # a part that changes as either moves, and its centroid moves with that part)
    rv = np.where(ok, r, np.inf)
    before = rv[np.maximum(first - 1, 0)]
    after = rv[np.minimum(last + 1, r.size - 1)]
    hidden = ((first > 0) & (before < r[first] - OCCLUDED)) | (
        (last < r.size - 1) & (after < r[last] - OCCLUDED))
    small = (chord <= SMALL) & (n >= 2) & ~hidden
    # the centre of the disc behind the arc: its centroid, pi/4 of the radius further out
    dist = np.maximum(np.hypot(cx - tx, cy - ty), 1e-6)
    push = math.pi / 4 * chord / 2 / dist
    cx, cy = cx + (cx - tx) * push, cy + (cy - ty) * push
    keep = np.flatnonzero(small)
    renum = np.full(k, -1)
    renum[keep] = np.arange(keep.size)
    run[ok] = renum[b]
    return np.stack([cx[keep], cy[keep]], axis=1), run, chord[keep] / 2


@dataclass(frozen=True)
class Tracked:
    """A scan's small objects, followed from the previous scan (track)."""
    centres: np.ndarray         # (k, 2) m, in the current pose's frame
    velocities: np.ndarray      # (k, 2) m/s, in that frame, the robot's own motion out
    radii: np.ndarray           # (k,) m: half the chord the scan sees of each
    found: np.ndarray           # (k,) bool: matched in the previous scan (else v is 0)
    run: np.ndarray             # (beams,) the object each beam belongs to, or -1
    grown: np.ndarray           # (k,) m its half chord grew by since the match (0 if none)

    @staticmethod
    def none(beams: int) -> 'Tracked':
        return Tracked(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), np.zeros(0, bool),
                       np.full(beams, -1), np.zeros(0))


def track(scan: dict, previous: dict, previous_pose, pose, dt: float) -> Tracked:
    """The scan's small objects (objects) with their velocities: each centre matched with
    the nearest centre of the previous scan's (moved into this frame by odometry) within
    MATCH, its shift over dt; an object not matched so, or that seems faster than
    MAX_LATERAL (matched with another one), is not found. Nothing is found where dt is
    not > 0."""
    r = np.asarray(scan['ranges'], np.float64)
    if not dt > 0 or r.size < 2:
        return Tracked.none(r.size)
    now, run, radii = objects(r, scan['angle_min'], scan['angle_increment'],
                              scan['range_min'], scan['range_max'], pose, pose)
    old, _, old_radii = objects(previous['ranges'], previous['angle_min'],
                                previous['angle_increment'], previous['range_min'],
                                previous['range_max'], previous_pose, pose)
    v = np.zeros_like(now)
    found = np.zeros(len(now), bool)
    grown = np.zeros(len(now))
    if len(now) and len(old):
        gap = np.hypot(now[:, None, 0] - old[None, :, 0], now[:, None, 1] - old[None, :, 1])
        match = gap.argmin(axis=1)
        v = (now - old[match]) / dt
        found = (gap[np.arange(len(now)), match] <= MATCH) & (
            np.hypot(v[:, 0], v[:, 1]) <= MAX_LATERAL)
        v[~found] = 0.0
        grown = np.where(found, radii - old_radii[match], 0.0)
    return Tracked(now, v, radii, found, run, grown)


def lateral_speeds(scan: dict, previous: dict, previous_pose, pose, dt: float, sectors: int,
                   fov: float, scale: float) -> np.ndarray:
    """Per sector, how fast the object its nearest return belongs to moves across the
    beam (m/s, positive = to the robot's left, counterclockwise), from the shift of its
    centre since the previous scan with the robot's own motion taken out, divided by
    scale and clipped to [-1, 1]; 0 where the nearest return is on a wide surface (a
    wall), on an object not found in the previous scan, or dt is not > 0."""
    return lateral_of(scan, track(scan, previous, previous_pose, pose, dt), sectors, fov,
                      scale)


def lateral_of(scan: dict, tracked: Tracked, sectors: int, fov: float,
               scale: float) -> np.ndarray:
    """lateral_speeds of the scan's tracked objects (track)."""
    out = np.zeros(sectors)
    r = np.asarray(scan['ranges'], np.float64)
    if not tracked.found.any():
        return out
    run, found, v = tracked.run, tracked.found, tracked.velocities
    angles, c, s = beam_directions(r.size, float(scan['angle_min']),
                                   float(scan['angle_increment']))
    idx, inside = beam_sectors(angles, sectors, fov)
    beams = np.flatnonzero(valid(r, scan['range_min'], scan['range_max']) & inside)
    if not beams.size:
        return out
    nearest = np.full(sectors, np.inf)
    np.minimum.at(nearest, idx[beams], r[beams])
    first = beams[r[beams] <= nearest[idx[beams]]]              # each sector's nearest beam
    sec, obj = idx[first], run[first]
    has = obj >= 0
    has[has] &= found[obj[has]]
    sec, beam, obj = sec[has], first[has], obj[has]
    lateral = -v[obj, 0] * s[beam] + v[obj, 1] * c[beam]
    out[sec] = lateral
    return np.clip(out / scale, -1.0, 1.0)
