# Copyright 2026 mld_nav maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The simulated world: walls, static and moving obstacles, a lidar and a differential-drive robot.

`World(spec)` simulates one `WorldSpec`. `pose` is the true pose; `odometry_pose` and
`odometry_velocity` are what the robot's odometry reports (the truth unless `spec.odometry`
says how it errs). `step(cmd, dt)` hands the command to the base, which applies it
`robot.control_delay` later and follows it with the first-order `robot.actuator_lag`, inside
the velocity and acceleration limits; it drives the exact arc of eqs. 1-8 over each piece of
the step in which the velocity is constant, moves the obstacles and checks for collisions
continuously; a collision ends the run: the robot stays at the contact pose and `collided`
stays True. Same spec (and seed) -> same run, bit for bit: randomness comes only from
generators derived from `spec.seed`, one stream each for range noise, dropout, false echoes,
odometry noise and every random-walking obstacle.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mld_nav.types import Pose2D, Scan, StaticMap, Twist2D
import numpy as np
import shapely
from shapely.geometry import Polygon
from sim_world.collision import first_collision
from sim_world.contact import Environment
from sim_world.crowd import Crowd
from sim_world.geometry import oriented, polygon_segments, wall_polygons
from sim_world.lidar import Lidar
from sim_world.motion import BounceMotion, make_motion, Motion
from sim_world.movers import Horizon, HORIZON_MIN
from sim_world.robot import (footprint_polygon, integrate_arc, lagged, limit_command,
                             outline_polygon)
from sim_world.spec import WorldSpec
from sim_world.validate import validate_spec

__all__ = ['World', 'ObstacleState']

_STREAM_NOISE, _STREAM_DROPOUT, _STREAM_WALK, _STREAM_SPURIOUS, _STREAM_ODOMETRY = 0, 1, 2, 3, 4
LAG_STEP = 0.02  # [s] longest sub-step while the base's velocity follows its lag


@dataclass(frozen=True, eq=False)
class ObstacleState:
    """One obstacle now: its polygon in the world frame and its velocity."""

    name: str
    polygon: Polygon  # [m] world frame, at the world's current time
    vx: float = 0.0  # [m/s]
    vy: float = 0.0  # [m/s]
    dynamic: bool = False  # it moves (False for static and frozen obstacles)


class _Pedestrian(Motion):
    """A crowd member seen as one moving obstacle: its motion is the crowd's (`Crowd`)."""

    def __init__(self, crowd: Crowd, k: int) -> None:
        self._crowd, self._k = crowd, k
        self.speed_bound = float(crowd.speed_bound[k])

    def position(self, t: float) -> tuple[float, float]:
        return self._crowd.position(self._k, t)

    def velocity(self, t: float) -> tuple[float, float]:
        return self._crowd.velocity(self._k, t)

    def present(self, t: float) -> bool:
        return self._crowd.present(self._k, t)


def _rng(seed: int, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=key))


class World:
    """The simulator of one `WorldSpec` (see the module docstring)."""

    def __init__(self, spec: WorldSpec) -> None:
        validate_spec(spec)
        self.spec = spec
        self.t = 0.0  # [s]
        self._clock = (0.0, 0.0)  # [s] running sum of the steps and its rounding error
        self.pose = spec.start
        self.velocity = Twist2D(0.0, 0.0)
        self.collided = False
        self._side = spec.robot.side
        self._outline = None if spec.robot.footprint == 'square' else np.asarray(
            spec.robot.outline())
        self._footprint_cache = (None, None)  # (pose, its footprint polygon)
        self._radius = spec.robot.circumradius
        self._pending: list[tuple[float, Twist2D]] = []  # delayed commands (time due, command)
        self._applied = Twist2D(0.0, 0.0)  # the command the base follows now
        self._odometry = None if spec.odometry.perfect else (spec.start, Twist2D(0.0, 0.0))
        self._odometry_rng = _rng(spec.seed, _STREAM_ODOMETRY)
        self._build_static(spec)
        self._build_dynamic(spec)
        self._lidar = Lidar(spec.lidar, _rng(spec.seed, _STREAM_NOISE),
                            _rng(spec.seed, _STREAM_DROPOUT), _rng(spec.seed, _STREAM_SPURIOUS))
        self.collided = self.clearance() <= 0.0

    # ---------------------------------------------------------------- construction
    def _build_static(self, spec: WorldSpec) -> None:
        walls = wall_polygons(spec.bounds, spec.wall_thickness)
        geoms = list(walls) + list(spec.static_obstacles)
        self._static_geoms = np.array(geoms, dtype=object)
        self._static_tree = shapely.STRtree(self._static_geoms)
        self._static_segs = polygon_segments(geoms)
        self._env = Environment(self._static_segs)

    def _build_dynamic(self, spec: WorldSpec) -> None:
        obs = spec.dynamic_obstacles
        self._dyn_shapes = np.array([oriented(o.shape) for o in obs],
                                    dtype=object)
        self._dyn_local_segs = [polygon_segments(s) for s in self._dyn_shapes]
        self._dyn_seg_counts = np.array([len(s) for s in self._dyn_local_segs], dtype=np.int64)
        self._dyn_segs_cat = (np.vstack(self._dyn_local_segs) if obs else np.zeros((0, 4)))
        self._dyn_coord_counts = shapely.get_num_coordinates(self._dyn_shapes)
        self._scan_segs = np.vstack([self._static_segs, self._dyn_segs_cat])  # scan() buffer
        self._dyn_reach = np.array(  # [m] radius of the circle around the origin holding it
            [np.hypot(*shapely.get_coordinates(s).T).max() for s in self._dyn_shapes])
        social = [i for i, o in enumerate(obs) if o.motion.kind == 'social']
        self._crowd = Crowd([obs[i] for i in social], self._dyn_reach[social],
                            self._static_segs, robot_xy=(spec.start.x, spec.start.y),
                            robot_radius=spec.robot.circumradius) if social else None
        members = {i: _Pedestrian(self._crowd, k) for k, i in enumerate(social)}
        self._motions = []
        for i, o in enumerate(obs):
            if i in members:
                self._motions.append(members[i])
                continue
            segs = self._dyn_local_segs[i]
            self._motions.append(make_motion(o, segs[:, :2].copy(), segs, self._env,
                                             _rng(spec.seed, _STREAM_WALK, i)))
        self._speed_bounds = np.array([m.speed_bound for m in self._motions])
        # bouncing and random-walking obstacles: local bounding boxes for the broad phase
        self._bouncers = [i for i, m in enumerate(self._motions) if isinstance(m, BounceMotion)]
        self._scripted = [i for i in range(len(obs)) if i not in set(self._bouncers)]
        self._bouncing = [self._motions[i] for i in self._bouncers]
        self._horizon = Horizon(self._static_tree, self._dyn_reach[self._bouncers],
                                self._speed_bounds[self._bouncers])
        boxes = shapely.bounds(self._dyn_shapes[self._bouncers]) if self._bouncers else (
            np.zeros((0, 4)))
        self._bouncer_lo, self._bouncer_hi = boxes[:, :2], boxes[:, 2:]
        self._dyn_pos = self._positions_at(0.0)
        self._dyn_cache = None  # current polygons, built on demand

    # ---------------------------------------------------------------- obstacles
    def _positions_at(self, t: float) -> np.ndarray:
        pos = np.zeros((len(self._motions), 2))
        if self._bouncers:  # at the end of their advance: the last knot, i.e. (x, y)
            pos[self._bouncers] = [(m.x, m.y) for m in self._bouncing]
        if self._scripted:
            pos[self._scripted] = [self._motions[i].position(t) for i in self._scripted]
        return pos

    def _moving_polygons(self, pos: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        """Polygons of the moving obstacles `idx` (all when None) with origins at pos (k, 2)."""
        shapes, counts = self._dyn_shapes, self._dyn_coord_counts
        if idx is not None:
            shapes, counts = shapes[idx], counts[idx]
        if shapes.size == 0:
            return shapes
        offsets = np.repeat(pos, counts, axis=0)
        return shapely.transform(shapes, lambda xy: xy + offsets)

    def _current_polygons(self) -> np.ndarray:
        if self._dyn_cache is None:
            self._dyn_cache = self._moving_polygons(self._dyn_pos)
        return self._dyn_cache

    # ---------------------------------------------------------------- sensing
    def footprint(self, pose: Pose2D | None = None) -> Polygon:
        """Return the robot's footprint at `pose` (default: now) [m]."""
        if pose is None:
            if self._footprint_cache[0] is not self.pose:
                self._footprint_cache = (self.pose, self._footprint_at(self.pose))
            return self._footprint_cache[1]
        return self._footprint_at(pose)

    def _footprint_at(self, pose: Pose2D) -> Polygon:
        if self._outline is None:
            return footprint_polygon(pose, self._side)
        return outline_polygon(pose, self._outline)

    @property
    def odometry_pose(self) -> Pose2D:
        """Return the pose the robot's odometry reports (odom frame = world frame at the start)."""
        return self.pose if self._odometry is None else self._odometry[0]

    @property
    def odometry_velocity(self) -> Twist2D:
        """Return the velocity the robot's odometry reports (robot frame)."""
        return self.velocity if self._odometry is None else self._odometry[1]

    def scan(self) -> Scan:
        """Return a lidar scan at the current time, from the sensor at spec.lidar.mount."""
        li = self.spec.lidar
        sensor = self.pose.compose(li.mount)
        segs = self._static_segs
        if self._motions:  # the moving segments, translated into their rows of a buffer
            segs, n = self._scan_segs, len(self._static_segs)
            off = np.repeat(self._dyn_pos, self._dyn_seg_counts, axis=0)
            np.add(self._dyn_segs_cat[:, :2], off, out=segs[n:, :2])
            np.add(self._dyn_segs_cat[:, 2:], off, out=segs[n:, 2:])
        ranges = self._lidar.measure(sensor.x, sensor.y, sensor.theta, segs)
        return Scan(ranges, li.angle_min, self._lidar.increment, li.range_min, li.range_max,
                    stamp=self.t, mount=li.mount)

    def clearance(self) -> float:
        """Minimum distance [m] between the footprint and any obstacle or wall (0 in contact)."""
        fp = self.footprint()
        _, dist = self._static_tree.query_nearest(fp, return_distance=True)
        best = float(dist.min()) if dist.size else math.inf
        if self._motions:
            # only obstacles whose enclosing circle is nearer than `best` can be nearer
            lower = (np.hypot(self._dyn_pos[:, 0] - self.pose.x, self._dyn_pos[:, 1] - self.pose.y)
                     - self._dyn_reach - self._radius)
            idx = np.flatnonzero(lower < best)
            if idx.size:
                polys = self._moving_polygons(self._dyn_pos[idx], idx)
                best = min(best, float(shapely.distance(fp, polys).min()))
        return best

    def obstacle_states(self) -> list[ObstacleState]:
        """Every obstacle now (static ones first, walls excluded), in the world frame."""
        states = [ObstacleState(f'static_{i}', p) for i, p in
                  enumerate(self.spec.static_obstacles)]
        polys = self._current_polygons()
        for i, (o, m) in enumerate(zip(self.spec.dynamic_obstacles, self._motions)):
            if not m.present(self.t):
                continue  # not in the arena now (entered later or left)
            vx, vy = m.velocity(self.t)
            states.append(ObstacleState(o.name or f'dynamic_{i}', polys[i], vx, vy,
                                        o.motion.kind != 'static'))
        return states

    def static_map(self) -> StaticMap:
        """Return the walled bounds and the static obstacles, for map-based planners."""
        return StaticMap(self.spec.bounds, tuple(self.spec.static_obstacles))

    # ---------------------------------------------------------------- stepping
    def step(self, cmd: Twist2D, dt: float) -> bool:
        """Send `cmd` to the base and advance `dt` [s]; return True when in collision."""
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'World.step: dt must be finite and > 0, got {dt!r}')
        t0, t1 = self.t, self._advance_clock(dt)
        robot = self.spec.robot
        if robot.control_delay > 0.0:
            self._pending.append((t0 + robot.control_delay, cmd))
        else:
            self._applied = cmd
        noise = self._odometry_noise()
        pieces = self._pieces(t0, t1)
        for k, (a, b) in enumerate(pieces):
            if k:  # the obstacles' positions at the start of this piece
                self._dyn_pos = self._positions_at(a)
            while self._pending and self._pending[0][0] <= a + 1e-9:
                self._applied = self._pending.pop(0)[1]
            self._advance_obstacles(a, b)
            self._drive(self._applied, a, dt if len(pieces) == 1 else b - a, noise)
        self.t = t1
        self._dyn_pos = self._positions_at(t1)
        self._dyn_cache = None
        return self.collided

    def _pieces(self, t0: float, t1: float) -> list[tuple[float, float]]:
        """Cut the step where a delayed command takes effect, and into LAG_STEP under a lag."""
        cuts = [t for t, _ in self._pending if t0 + 1e-9 < t < t1 - 1e-9]
        lag = self.spec.robot.actuator_lag
        if lag > 0.0:
            n = max(int(math.ceil((t1 - t0) / min(LAG_STEP, lag) - 1e-9)), 1)
            cuts += [t0 + (t1 - t0) * i / n for i in range(1, n)]
        if not cuts:
            return [(t0, t1)]
        edges = [t0] + sorted(set(cuts)) + [t1]
        return list(zip(edges, edges[1:]))

    def _drive(self, cmd: Twist2D, t0: float, h: float, noise: tuple[float, float]) -> None:
        """Drive `cmd` through the base's lag and limits for h [s] from t0, checking contact."""
        if self.collided:
            self.velocity = Twist2D(0.0, 0.0)
        else:
            robot = self.spec.robot
            vel = limit_command(lagged(cmd, self.velocity, robot.actuator_lag, h)
                                if robot.actuator_lag > 0.0 else cmd, self.velocity, robot, h)
            tau = self._sweep(vel, t0, h)
            if tau is None:
                self.pose = integrate_arc(self.pose, vel.v, vel.omega, h)
                self.velocity = vel
            else:
                self.pose = integrate_arc(self.pose, vel.v, vel.omega, tau)
                self.velocity = Twist2D(0.0, 0.0)
                self.collided = True
                h = tau
                self._integrate_odometry(vel, h, noise)
                return
        self._integrate_odometry(self.velocity, h, noise)

    def _odometry_noise(self) -> tuple[float, float]:
        """Return the odometry's velocity errors over the next step, (v [m/s], omega [rad/s])."""
        o = self.spec.odometry
        if self._odometry is None or not (o.v_noise or o.omega_noise):
            return 0.0, 0.0
        n = self._odometry_rng.normal(0.0, 1.0, 2)
        return float(n[0]) * o.v_noise, float(n[1]) * o.omega_noise

    def _integrate_odometry(self, vel: Twist2D, h: float, noise: tuple[float, float]) -> None:
        """Dead reckoning of what the wheels report: the velocity scaled and noisy, for h [s]."""
        if self._odometry is None:
            return
        o = self.spec.odometry
        moving = vel.v != 0.0 or vel.omega != 0.0  # a robot at rest reports rest
        measured = Twist2D(vel.v * (1.0 + o.v_scale) + noise[0] * moving,
                           vel.omega * (1.0 + o.omega_scale) + noise[1] * moving)
        pose = integrate_arc(self._odometry[0], measured.v, measured.omega, h) if h > 0.0 \
            else self._odometry[0]
        self._odometry = (pose, measured)

    def _advance_obstacles(self, t0: float, t1: float) -> None:
        """Move every obstacle to t1; bouncers nowhere near a fixed segment fly straight."""
        if self._crowd is not None:  # the pedestrians see the robot as it is at t0
            p, v = self.pose, self.velocity.v
            moving = (v * math.cos(p.theta), v * math.sin(p.theta))
            self._crowd.advance(t0, t1, (p.x, p.y), moving, self._radius)
        if self._bouncers:  # the scripted motions need no advancing
            pos = self._dyn_pos[self._bouncers]
            reach = (self._speed_bounds[self._bouncers] * (t1 - t0))[:, None]  # any heading
            free = self._env.boxes_are_free(pos + self._bouncer_lo - reach,
                                            pos + self._bouncer_hi + reach)
            check = ~free
            if int(check.sum()) >= HORIZON_MIN:  # fewer: their tests are cheaper than a query
                safe = self._horizon.safe(pos, check, t0, t1)
            else:
                safe = np.zeros_like(check)
            for m, f, s in zip(self._bouncing, free.tolist(), safe.tolist()):
                m.advance(t0, t1, f, s)

    def _advance_clock(self, dt: float) -> float:
        """Return the time after one more step of dt [s], a compensated (Neumaier) sum of steps."""
        total, err = self._clock
        new = total + dt
        err += (total - new) + dt if abs(total) >= abs(dt) else (dt - new) + total
        self._clock = (new, err)
        return new + err

    def _sweep(self, vel: Twist2D, t0: float, dt: float) -> float | None:
        """Time of first contact [s] after t0 while driving vel for dt, or None."""
        p0 = self.pose
        reach = abs(vel.v) * dt + self._radius  # [m] the robot stays in this disc
        win = shapely.box(p0.x - reach, p0.y - reach, p0.x + reach, p0.y + reach)
        static = self._static_geoms[self._static_tree.query(win)]
        moving = np.zeros(0, dtype=np.int64)
        if self._motions:
            gap = (np.hypot(self._dyn_pos[:, 0] - p0.x, self._dyn_pos[:, 1] - p0.y)
                   - self._dyn_reach - self._speed_bounds * dt)
            moving = np.flatnonzero(gap <= reach)
        if static.size == 0 and moving.size == 0:
            return None
        bound = abs(vel.v) + abs(vel.omega) * self._radius
        if moving.size:
            bound += float(self._speed_bounds[moving].max())

        def distance(tau: float) -> float:
            fp = self.footprint(integrate_arc(p0, vel.v, vel.omega, tau))
            d = float(shapely.distance(fp, static).min()) if static.size else math.inf
            if moving.size:
                pos = np.array([self._motions[i].position(t0 + tau) for i in moving.tolist()])
                polys = self._moving_polygons(pos, moving)
                d = min(d, float(shapely.distance(fp, polys).min()))
            return d

        return first_collision(distance, dt, bound)
