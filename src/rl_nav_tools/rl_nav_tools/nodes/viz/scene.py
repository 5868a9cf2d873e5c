"""Foxglove messages of a navigation scene, from plain values (no ROS here):

    robot_entities(name, frame, pose, goal, path, radius, stamp_ns) -> [SceneEntity]
    scan_message(frame, pose, ranges, angle_min, angle_increment, range_max, stamp_ns)
    grid_message(frame, cells, origin, resolution, stamp_ns)       (the room, from map)
    layout(names, spacing) -> {name: (x, y)}  and  frame_transforms(...)  (rooms side by side)
    episode_log(robot, outcome, steps, episode_return, stamp_ns)

Everything is drawn in each robot's odometry frame; frame_transforms place those frames in
one 'world' frame so that several robots (each in its own room) are seen side by side.
"""

from __future__ import annotations

import math

import numpy as np
from foxglove.messages import (Color, CylinderPrimitive, FrameTransform, FrameTransforms,
                               Grid, LaserScan, LinePrimitive, LinePrimitiveLineType, Log,
                               LogLevel, PackedElementField, PackedElementFieldNumericType,
                               Point3, Pose, Quaternion, SceneEntity, SceneUpdate,
                               SpherePrimitive, TextPrimitive, Timestamp, Vector2, Vector3)

WORLD_FRAME = 'world'
ROBOT = Color(r=0.12, g=0.43, b=0.86, a=1.0)
GOAL = Color(r=0.12, g=0.67, b=0.24, a=0.9)
PATH = Color(r=0.12, g=0.43, b=0.86, a=0.6)
OUTCOME_COLOURS = {'goal': GOAL, 'collision': Color(r=0.85, g=0.2, b=0.15, a=1.0),
                   'timeout': Color(r=0.85, g=0.6, b=0.1, a=1.0),
                   'aborted': Color(r=0.5, g=0.5, b=0.5, a=1.0)}


def stamp(ns: int) -> Timestamp:
    ns = max(int(ns), 0)
    return Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def planar_pose(x: float, y: float, yaw: float = 0.0, z: float = 0.0) -> Pose:
    return Pose(position=Vector3(x=float(x), y=float(y), z=float(z)),
                orientation=Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)))


def robot_entities(name: str, frame: str, pose, goal, path, radius: float, stamp_ns: int,
                   last_outcome: str | None = None) -> list[SceneEntity]:
    """The robot (a disc with a heading mark), its goal and its recent path."""
    t = stamp(stamp_ns)
    x, y, yaw = (float(v) for v in pose)
    heading = [Point3(x=x, y=y, z=0.11),
               Point3(x=x + radius * math.cos(yaw), y=y + radius * math.sin(yaw), z=0.11)]
    label = name or 'robot'
    robot = SceneEntity(
        timestamp=t, frame_id=frame, id=f'robot/{label}', frame_locked=False,
        cylinders=[CylinderPrimitive(pose=planar_pose(x, y, yaw, 0.05),
                                     size=Vector3(x=2 * radius, y=2 * radius, z=0.1),
                                     bottom_scale=1.0, top_scale=1.0, color=ROBOT)],
        lines=[LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=0.03,
                             points=heading, color=Color(r=1.0, g=1.0, b=1.0, a=1.0))],
        texts=[TextPrimitive(pose=planar_pose(x, y, 0.0, 0.35), billboard=True, font_size=14.0,
                             scale_invariant=True, color=OUTCOME_COLOURS.get(
                                 last_outcome, ROBOT),
                             text=label + (f' ({last_outcome})' if last_outcome else ''))])
    entities = [robot]
    if goal is not None:
        entities.append(SceneEntity(
            timestamp=t, frame_id=frame, id=f'goal/{label}',
            spheres=[SpherePrimitive(pose=planar_pose(goal[0], goal[1], 0.0, 0.05),
                                     size=Vector3(x=0.25, y=0.25, z=0.25), color=GOAL)]))
    if len(path) >= 2:
        entities.append(SceneEntity(
            timestamp=t, frame_id=frame, id=f'path/{label}',
            lines=[LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=0.03,
                                 points=[Point3(x=float(px), y=float(py), z=0.02)
                                         for px, py in path], color=PATH)]))
    return entities


def scene_update(entities) -> SceneUpdate:
    return SceneUpdate(entities=list(entities))


def scan_message(frame: str, pose, ranges, angle_min: float, angle_increment: float,
                 range_max: float, stamp_ns: int) -> LaserScan:
    """The scan drawn from the robot's pose in the odometry frame (no TF needed). Non-finite
    and out-of-range readings become range_max + 1 (Foxglove draws no point there)."""
    r = np.asarray(ranges, np.float64)
    r = np.where(np.isfinite(r) & (r >= 0), r, range_max + 1.0)
    n = len(r)
    return LaserScan(timestamp=stamp(stamp_ns), frame_id=frame,
                     pose=planar_pose(pose[0], pose[1], pose[2], 0.1),
                     start_angle=float(angle_min),
                     end_angle=float(angle_min + angle_increment * max(n - 1, 0)),
                     ranges=[float(v) for v in r], intensities=[])


def grid_message(frame: str, cells: np.ndarray, origin, resolution: float,
                 stamp_ns: int) -> Grid:
    """An occupancy grid (rows = y, columns = x, int8 0..100, -1 unknown) as a Grid with one
    uint8 field 'occupancy'; color it in the 3D panel by that field."""
    cells = np.asarray(cells)
    rows, columns = cells.shape
    data = np.where(cells < 0, 50, np.clip(cells, 0, 100)).astype(np.uint8)
    return Grid(timestamp=stamp(stamp_ns), frame_id=frame,
                pose=planar_pose(origin[0], origin[1], 0.0, 0.0), column_count=columns,
                cell_size=Vector2(x=float(resolution), y=float(resolution)),
                row_stride=columns, cell_stride=1,
                fields=[PackedElementField(name='occupancy', offset=0,
                                           type=PackedElementFieldNumericType.Uint8)],
                data=data.tobytes())


def layout(names, spacing: float) -> dict[str, tuple[float, float]]:
    """Where each robot's odometry frame sits in the world frame: a square-ish grid of
    rooms `spacing` m apart, in the order given."""
    names = list(names)
    columns = max(int(math.ceil(math.sqrt(len(names)))), 1)
    return {name: ((k % columns) * spacing, -(k // columns) * spacing)
            for k, name in enumerate(names)}


def frame_transforms(frames: dict[str, tuple[float, float]], stamp_ns: int) -> FrameTransforms:
    """world -> each odometry frame, translated by its layout offset."""
    t = stamp(stamp_ns)
    return FrameTransforms(transforms=[
        FrameTransform(timestamp=t, parent_frame_id=WORLD_FRAME, child_frame_id=frame,
                       translation=Vector3(x=float(x), y=float(y), z=0.0),
                       rotation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0))
        for frame, (x, y) in frames.items()])


def episode_log(robot: str, outcome: str, steps: int, episode_return: float,
                deterministic: bool, stamp_ns: int) -> Log:
    level = LogLevel.Info if outcome == 'goal' else LogLevel.Warning
    kind = 'evaluation' if deterministic else 'training'
    return Log(timestamp=stamp(stamp_ns), level=level, name=robot or 'robot',
               message=f"{robot or 'robot'}: {outcome} after {steps} steps, return "
                       f'{episode_return:.2f} ({kind} episode)')
