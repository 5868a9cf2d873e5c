"""Pure checks behind the conformance suite: each returns the problems it found (empty =
conforming), so a failure names what is wrong. No ROS here: tests/conformance/test_checks.py
feeds them broken messages to show that each one can fail."""

from __future__ import annotations

import math

import numpy as np

RANGE_SLACK = 1e-3        # m: finite ranges may exceed [range_min, range_max] by this


def stamp_ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def beam_angles(scan) -> np.ndarray:
    return scan.angle_min + np.arange(len(scan.ranges)) * scan.angle_increment


def scan_problems(scan) -> list[str]:
    """sensor_msgs/LaserScan against REP-117 and the message's own definition."""
    out = []
    n = len(scan.ranges)
    if n < 2:
        out.append(f'{n} ranges; a scan needs at least 2 beams')
        return out
    if not scan.header.frame_id:
        out.append('header.frame_id is empty')
    inc = scan.angle_increment
    if not (math.isfinite(inc) and inc > 0):
        out.append(f'angle_increment {inc} must be finite and > 0 (counter-clockwise beams)')
        return out
    span = scan.angle_max - scan.angle_min
    if abs(span - (n - 1) * inc) > 0.5 * inc:
        out.append(f'angle_max - angle_min = {span:.6f} rad but {n} beams at {inc:.6f} rad '
                   f'span {(n - 1) * inc:.6f}: angle_max must be the last beam\'s angle')
    if span > 2 * math.pi + 1e-6:
        out.append(f'the beams span {span:.4f} rad, more than a full turn')
    lo, hi = scan.range_min, scan.range_max
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi):
        out.append(f'need 0 <= range_min < range_max, finite; got {lo}, {hi}')
        return out
    r = np.asarray(scan.ranges, dtype=np.float64)
    finite = np.isfinite(r)
    bad = finite & ((r < lo - RANGE_SLACK) | (r > hi + RANGE_SLACK))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        out.append(f'{int(bad.sum())} finite range(s) outside [range_min, range_max] = '
                   f'[{lo}, {hi}] (e.g. ranges[{i}] = {r[i]}); REP-117 wants +inf for no '
                   'return and -inf for too close')
    if not finite.any() and not np.isinf(r).any():
        out.append('every range is NaN')
    if len(scan.intensities) not in (0, n):
        out.append(f'{len(scan.intensities)} intensities for {n} ranges (must be 0 or equal)')
    if not (math.isfinite(scan.scan_time) and scan.scan_time >= 0
            and math.isfinite(scan.time_increment)):
        out.append(f'scan_time ({scan.scan_time}) must be finite and >= 0, time_increment '
                   f'({scan.time_increment}) finite')
    return out


def yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def odom_problems(odom) -> list[str]:
    """nav_msgs/Odometry of a planar robot (REP-103/105)."""
    out = []
    if not odom.header.frame_id:
        out.append('header.frame_id is empty (the odom frame)')
    if not odom.child_frame_id:
        out.append('child_frame_id is empty (the base frame)')
    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    values = [p.x, p.y, p.z, q.x, q.y, q.z, q.w, odom.twist.twist.linear.x,
              odom.twist.twist.angular.z]
    if not all(math.isfinite(v) for v in values):
        out.append(f'non-finite pose or twist: {values}')
        return out
    norm = math.sqrt(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2)
    if abs(norm - 1.0) > 1e-3:
        out.append(f'orientation quaternion has norm {norm:.6f}, not 1')
    if abs(q.x) > 1e-3 or abs(q.y) > 1e-3:
        out.append(f'orientation is not a rotation about z (x={q.x}, y={q.y}): a planar '
                   'robot should not roll or pitch')
    return out


def stamp_problems(scan_stamps: list[int], odom_stamps: list[int]) -> list[str]:
    """Each step's scan and odometry carry one stamp; stamps increase (ns lists, in the
    order received)."""
    out = []
    for name, stamps in (('scan', scan_stamps), ('odom', odom_stamps)):
        back = [(a, b) for a, b in zip(stamps, stamps[1:]) if b <= a]
        if back:
            out.append(f'{name} stamps do not increase: {back[0][0]} then {back[0][1]} ns '
                       f'({len(back)} time(s))')
    odom_set = set(odom_stamps)
    # the last scans may still be waiting for their odometry
    unmatched = [s for s in scan_stamps[:-2] if s not in odom_set]
    if unmatched:
        near = min(odom_stamps, key=lambda o: abs(o - unmatched[0])) if odom_stamps else None
        out.append(f'{len(unmatched)} of {len(scan_stamps) - 2} scans have no odometry with '
                   f'the same stamp (e.g. scan {unmatched[0]} ns, nearest odom {near} ns)')
    return out


def sector_min(scan, centre: float, half_width: float) -> float:
    """Smallest valid range (m) of the beams within centre +- half_width (rad); inf if
    none; -inf counts as 0."""
    r = np.asarray(scan.ranges, dtype=np.float64)
    rel = (beam_angles(scan) - centre + math.pi) % (2 * math.pi) - math.pi
    sel = (np.abs(rel) <= half_width) & ~np.isnan(r)
    if not sel.any():
        return math.inf
    vals = np.where(np.isneginf(r[sel]), 0.0, r[sel])
    return float(vals.min())


def nearest_return(scan) -> tuple[float, float]:
    """(range m, bearing rad) of the closest finite return; (inf, 0) if there is none."""
    r = np.asarray(scan.ranges, dtype=np.float64)
    ok = np.isfinite(r)
    if not ok.any():
        return math.inf, 0.0
    i = int(np.flatnonzero(ok)[np.argmin(r[ok])])
    return float(r[i]), float(beam_angles(scan)[i])


def rotation_shift(before, after, max_shift: int) -> tuple[int, float]:
    """The beam shift k (|k| <= max_shift) best explaining after[j] = before[j + k], with
    the median absolute difference (m) over beams valid in both; ranges capped at
    range_max, comparing only beams with a return in at least one of the scans."""
    a = np.asarray(before.ranges, dtype=np.float64)
    b = np.asarray(after.ranges, dtype=np.float64)
    cap = min(before.range_max, after.range_max)
    a = np.where(np.isposinf(a), cap, np.minimum(a, cap))
    b = np.where(np.isposinf(b), cap, np.minimum(b, cap))
    n = len(a)
    best = (0, math.inf)
    for k in range(-max_shift, max_shift + 1):
        j = np.arange(max(0, -k), min(n, n - k))
        if len(j) < n // 3:
            continue
        aj, bj = a[j + k], b[j]
        informative = np.isfinite(aj) & np.isfinite(bj) & (np.minimum(aj, bj) < cap)
        d = np.abs(bj - aj)[informative]        # beams with a return in at least one
        if len(d) and np.median(d) < best[1]:
            best = (k, float(np.median(d)))
    return best


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def flat_surface_ahead(scan, half_width: float = 0.4):
    """(distance m, normal angle rad, rms m) of a straight surface filling the beams within
    +-half_width of straight ahead, fitted to their returns; None if some beam there has
    no finite return."""
    r = np.asarray(scan.ranges, dtype=np.float64)
    a = beam_angles(scan)
    rel = (a + math.pi) % (2 * math.pi) - math.pi
    sel = np.abs(rel) <= half_width
    if sel.sum() < 5 or not np.all(np.isfinite(r[sel])):
        return None
    pts = np.column_stack([r[sel] * np.cos(rel[sel]), r[sel] * np.sin(rel[sel])])
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre)
    normal = vt[1]                        # perpendicular to the best-fit line
    if normal @ centre < 0:
        normal = -normal
    rms = float(np.sqrt(np.mean(((pts - centre) @ normal) ** 2)))
    return float(normal @ centre), float(math.atan2(normal[1], normal[0])), rms
