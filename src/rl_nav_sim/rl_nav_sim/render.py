"""Render a world, robots, goals, scan rays and trajectories to an image (PNG).

For people to look at: a top view, y up, 1 px = 1 / pixels_per_metre m.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
from PIL import Image, ImageDraw

from rl_nav_sim.environment.world import Box, Circle, Polygon, World

COLOURS = {'background': (250, 250, 247), 'obstacle': (70, 70, 80), 'moving': (200, 120, 40),
           'robot': (30, 110, 220), 'goal': (30, 170, 60), 'ray': (235, 80, 80),
           'path': (30, 110, 220), 'start': (120, 120, 120)}


class Canvas:
    def __init__(self, world: World, pixels_per_metre: float = 60.0, margin: float = 0.3):
        self.world, self.scale, self.margin = world, pixels_per_metre, margin
        w = int((world.size[0] + 2 * margin) * pixels_per_metre)
        h = int((world.size[1] + 2 * margin) * pixels_per_metre)
        self.image = Image.new('RGB', (w, h), COLOURS['background'])
        self.draw = ImageDraw.Draw(self.image)
        self._draw_world()

    def px(self, x, y):
        return ((x + self.margin) * self.scale,
                self.image.height - (y + self.margin) * self.scale)

    def _draw_world(self):
        world = self.world
        for poly in world.polygons():
            self.draw.polygon([self.px(*p) for p in poly], fill=COLOURS['obstacle'])
        for ob in world.obstacles:
            if isinstance(ob, Circle):
                self.circle(ob.center, ob.radius, COLOURS['obstacle'])
            elif not isinstance(ob, (Box, Polygon)):
                raise TypeError(f'cannot draw {ob!r}')

    def circle(self, centre, radius, fill=None, outline=None, width=1):
        x, y = self.px(*centre)
        r = radius * self.scale
        self.draw.ellipse([x - r, y - r, x + r, y + r], fill=fill, outline=outline, width=width)

    def robot(self, pose, radius, colour=COLOURS['robot']):
        self.circle(pose[:2], radius, outline=colour, width=3)
        tip = (pose[0] + radius * math.cos(pose[2]), pose[1] + radius * math.sin(pose[2]))
        self.draw.line([self.px(*pose[:2]), self.px(*tip)], fill=colour, width=3)

    def goal(self, goal, tolerance=0.15):
        self.circle(goal, tolerance, fill=COLOURS['goal'])

    def scan(self, pose, ranges, angle_min, angle_increment, every=4):
        for k in range(0, len(ranges), every):
            r = ranges[k]
            if not np.isfinite(r):
                continue
            a = pose[2] + angle_min + k * angle_increment
            end = (pose[0] + r * math.cos(a), pose[1] + r * math.sin(a))
            self.draw.line([self.px(*pose[:2]), self.px(*end)], fill=COLOURS['ray'], width=1)

    def path(self, points, colour=COLOURS['path']):
        pts = [self.px(x, y) for x, y in np.asarray(points)[:, :2]]
        if len(pts) > 1:
            self.draw.line(pts, fill=colour, width=2)

    def moving(self, circles):
        for cx, cy, r in np.asarray(circles).reshape(-1, 3):
            self.circle((cx, cy), r, fill=COLOURS['moving'])

    def save(self, path):
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.image.save(path, format='PNG')
        return path


def render_episode(world: World, trajectory, goal, robot_radius: float, scan=None,
                   lidar=None, moving=None, path=None, pixels_per_metre: float = 60.0):
    """One episode: trajectory (N, 3) poses, goal (x, y), optional last scan; PIL image."""
    canvas = Canvas(world, pixels_per_metre)
    trajectory = np.asarray(trajectory, dtype=float).reshape(-1, 3)
    if moving is not None:
        canvas.moving(moving)
    canvas.goal(goal)
    canvas.circle(trajectory[0, :2], robot_radius * 0.5, fill=COLOURS['start'])
    canvas.path(trajectory)
    if scan is not None and lidar is not None:
        canvas.scan(trajectory[-1], scan, lidar.angle_min, lidar.angle_increment)
    canvas.robot(trajectory[-1], robot_radius)
    if path is not None:
        canvas.save(path)
    return canvas.image
