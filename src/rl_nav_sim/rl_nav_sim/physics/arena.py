"""Arena: one world's physics (a pymunk space) with its robots and moving obstacles.

Static obstacles are static pymunk shapes, moving obstacles kinematic circles that go back
and forth along their waypoints, robots dynamic circles whose velocity is set from their
drive every substep (the contact solver then stops them at walls and lets moving
obstacles push them). Contacts involving a robot are recorded per substep.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from rl_nav_sim.physics.robot import RobotConfig
from rl_nav_sim.environment.world import World

ROBOT = 1
OBSTACLE = 2


class _Mover:
    """Kinematic circle following its waypoints back and forth at constant speed."""

    def __init__(self, space: pymunk.Space, obstacle):
        self.radius = obstacle.radius
        self.speed = obstacle.speed
        self.path = np.asarray(obstacle.waypoints, dtype=float)
        self.body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.body.position = tuple(self.path[0])
        self.shape = pymunk.Circle(self.body, self.radius)
        self.shape.collision_type = OBSTACLE
        space.add(self.body, self.shape)
        self.reset()

    def reset(self):
        self.body.position = tuple(self.path[0])
        self.target, self.direction = 1, 1

    def update(self, dt: float):
        pos = np.array(self.body.position)
        target = self.path[self.target]
        delta = target - pos
        dist = float(np.hypot(*delta))
        if dist <= self.speed * dt or dist < 1e-9:
            self.body.position = tuple(target)
            nxt = self.target + self.direction
            if not 0 <= nxt < len(self.path):
                self.direction = -self.direction
                nxt = self.target + self.direction
            self.target = nxt
            delta = self.path[self.target] - target
            dist = float(np.hypot(*delta))
        self.body.velocity = tuple(delta / max(dist, 1e-9) * self.speed)


class Arena:
    """A world, its pymunk space, and the robots (indices into the simulator) inside it."""

    def __init__(self, world: World, robot: RobotConfig, robot_ids: list[int]):
        self.robot_cfg = robot
        self.robot_ids = list(robot_ids)
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.on_collision(ROBOT, None, pre_solve=self._on_contact)
        self.bodies, self.shapes, self._shape_robot = [], [], {}
        moment = pymunk.moment_for_circle(robot.mass, 0.0, robot.radius)
        for j, rid in enumerate(self.robot_ids):
            body = pymunk.Body(robot.mass, moment)
            shape = pymunk.Circle(body, robot.radius)
            shape.collision_type = ROBOT
            shape.friction = 0.0
            shape.filter = pymunk.ShapeFilter(group=j + 1)   # queries can skip own body
            body.position = (-10.0 - 3 * j, -10.0)      # parked outside until placed
            body.velocity_func = self._make_drive(j)
            self.space.add(body, shape)
            self.bodies.append(body)
            self.shapes.append(shape)
            self._shape_robot[shape] = j
        self.touching = np.zeros(len(self.robot_ids), dtype=bool)
        self.drive = [(0.0, 0.0)] * len(self.robot_ids)   # commanded v, w per robot
        self._touched_now = np.zeros(len(self.robot_ids), dtype=bool)
        self._touched_last = np.zeros(len(self.robot_ids), dtype=bool)
        self._static_shapes = []
        self._static_body = None
        self.movers: list[_Mover] = []
        self.set_world(world)

    # ---- world ------------------------------------------------------------------------
    def set_world(self, world: World):
        """Replace the static and moving obstacles by those of world."""
        if self._static_body is not None:
            self.space.remove(self._static_body, *self._static_shapes)
        for mover in self.movers:
            self.space.remove(mover.body, mover.shape)
        self.world = world
        # A static body of this world's own, removed with its shapes at the next world: a
        # pymunk body keeps every shape ever attached to it, so shapes on the space's
        # shared static body would pile up over a long run (the soak found ~0.1 MB/reset).
        static = self._static_body = pymunk.Body(body_type=pymunk.Body.STATIC)
        shapes = [pymunk.Poly(static, [tuple(p) for p in poly]) for poly in world.polygons()]
        shapes += [pymunk.Circle(static, r, (cx, cy)) for cx, cy, r in world.circles()]
        for shape in shapes:
            shape.collision_type = OBSTACLE
            shape.friction = 0.0
        self.space.add(static, *shapes)
        self._static_shapes = shapes
        self.movers = [_Mover(self.space, m) for m in world.moving]
        self.segments = world.segments()
        self.circles = world.circles()

    def moving_circles(self) -> np.ndarray:
        """Current moving obstacles as (M, 3) cx, cy, r."""
        return np.array([(*m.body.position, m.radius) for m in self.movers],
                        dtype=float).reshape(-1, 3)

    # ---- robots -----------------------------------------------------------------------
    def place(self, j: int, pose):
        body = self.bodies[j]
        body.position = (float(pose[0]), float(pose[1]))
        body.angle = float(pose[2])
        body.velocity = (0.0, 0.0)
        body.angular_velocity = 0.0
        self._touched_last[j] = False
        self.space.reindex_shapes_for_body(body)

    def _make_drive(self, j: int):
        """velocity_func of robot j: the wheels set the velocity, then the contact solver
        corrects it (pymunk integrates velocities before solving, positions after)."""
        def drive(body, gravity, damping, dt):
            v, w = self.drive[j]
            a = body.angle
            body.velocity = (v * math.cos(a), v * math.sin(a))
            body.angular_velocity = w
        return drive

    def _on_contact(self, arbiter, space, data):
        for shape in arbiter.shapes:
            j = self._shape_robot.get(shape)
            if j is not None:
                self._touched_now[j] = True

    def substep(self, drive, dt: float):
        """Drive robots at body-frame (v, w) pairs for dt seconds; move obstacles; step."""
        self.drive = drive
        # Free robots move at the new command in this very substep (no actuation lag); a
        # robot touching something keeps the velocity the solver left it, so it does not
        # push into the obstacle (the command is re-applied before solving, in _drive).
        for j, body in enumerate(self.bodies):
            if not self._touched_last[j]:
                v, w = drive[j]
                a = body.angle
                body.velocity = (v * math.cos(a), v * math.sin(a))
                body.angular_velocity = w
        self._touched_now[:] = False
        for mover in self.movers:
            mover.update(dt)
        self.space.step(dt)
        self._touched_last[:] = self._touched_now
        self.touching |= self._touched_now

    def poses(self) -> np.ndarray:
        return np.array([(b.position.x, b.position.y, b.angle) for b in self.bodies])

    def body_twists(self) -> np.ndarray:
        """Actual (v forward, w) of each robot in its own frame, after contacts."""
        out = np.empty((len(self.bodies), 2))
        for j, b in enumerate(self.bodies):
            vx, vy = b.velocity
            a = b.angle
            out[j, 0] = vx * math.cos(a) + vy * math.sin(a)
            out[j, 1] = b.angular_velocity
        return out
