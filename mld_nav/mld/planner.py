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
MLDPlanner: the multilayer decision planner of Kamil et al. 2017 (flowchart, paper Fig. 6).

One step per scan: sensor reading -> obstacle detectable? -> record obstacle positions in two
successive iterations (tracking.py, sensing_circles.py) -> static or dynamic -> does it cut the
path? -> if not, goal seeking (eqs. 9-10); if so, deviate by the priority behaviour
(eqs. 14-16, priority.py), ranked through the scan memory when the straight way is known to be
blocked (escape.py) -> new position found? no: failure (stop and say why) -> navigate to it
(command.py) -> goal reached?
"""

from __future__ import annotations

import dataclasses
import functools
import math

from mld_nav.mld import inputs, kernels
from mld_nav.mld.command import brake, velocity_command
from mld_nav.mld.config import MLDConfig
from mld_nav.mld.debug import build_debug
from mld_nav.mld.escape import ScanMemory, surface_samples
from mld_nav.mld.evasion import evasive_command, held_contact, shield, StaticContact
from mld_nav.mld.geometry import clearance, segment_distance, wrap_angles
from mld_nav.mld.latency import CommandForecast, shifted_frame
from mld_nav.mld.patience import GiveWay, Patience, reactive_frame
from mld_nav.mld.perception import scan_problem
from mld_nav.mld.priority import (build_candidates, footprint_free_distance, sweep_polygon,
                                  trajectory_penalty)
from mld_nav.mld.safety import braking_room, crosses_predictions, evaluate_dynamic
from mld_nav.mld.scaling import robot_scaled
from mld_nav.mld.sensing_circles import circle_counts, compare_counts
from mld_nav.mld.tracking import ObstacleTracker, TrackFrame
from mld_nav.mld.visibility import motion_limits, scan_sees_rear
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.types import (DebugInfo, Decision, Goal, Pose2D, Scan, StaticMap, Status, Twist2D,
                           wrap_angle)
import numpy as np

__all__ = ['MLDPlanner']


class MLDPlanner(Planner):
    """The MLD planner: `reset(goal)`, then `step(scan, pose, velocity, t)` per scan."""

    name = 'mld'
    map_based = False

    def __init__(self, limits: RobotLimits, seed: int = 0, config: MLDConfig | None = None,
                 **overrides):
        self.limits = limits
        self.seed = seed  # the planner is deterministic; kept for the common constructor
        given = (config or MLDConfig()).replace(**overrides) if overrides else (
            config or MLDConfig())
        self.config = robot_scaled(given, limits)  # the effective parameters (scaling.py)
        self.tracker = ObstacleTracker(self.config)
        self.forecast = CommandForecast(limits)
        self.patience = Patience(self.config.patience, self.config.patience_hold,
                                 self.config.stall_progress)
        self.give_way = GiveWay()
        kernels.warm_up()  # compiled (or loaded) here, not at the first scan
        self.goal: Goal | None = None
        self.memory: ScanMemory | None = None
        self._clear_run()

    def _clear_run(self) -> None:
        self.forecast.reset()
        self.patience.reset()
        self.give_way.reset()
        self._last_t: float | None = None
        self._last_pose: Pose2D | None = None
        self._last_cmd = Twist2D()
        self._prev_points = np.zeros((0, 2))
        self._prev_heading: float | None = None
        self._start: tuple[float, float] | None = None
        self._blocked_since: float | None = None
        self._goal_hidden_since: float | None = None
        self._best: tuple[float, float] | None = None  # (distance to goal, when)
        self._rear_seen = True  # the last scan covers the rear half-plane (visibility.py)
        self._held = False  # the last decision was held by moving obstacles (patience.py)

    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Forget the previous run and aim for `goal` (the static map is not used)."""
        self.goal = goal
        self.tracker.reset()
        self.memory = None
        self._clear_run()

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """One decision per scan; never raises (bad input: a defined, safe decision)."""
        ref = inputs.measured_velocity(velocity, self._last_cmd)
        try:
            decision = self._step(scan, pose, ref, float(t))
        except Exception as exc:  # noqa: BLE001 - the contract: step never raises
            decision = Decision(brake(self.limits, ref), Status.RUNNING,
                                f'internal error: {type(exc).__name__}: {exc}')
        self.sent(decision.cmd, t)  # until the node says otherwise (`sent`)
        return decision

    def sent(self, cmd: Twist2D, t: float) -> None:
        """
        Take the command sent for the step at `t`: the decided one, then the node's (its caps).

        The forecast then rolls the base forward on it, not on the faster one decided.
        """
        self._last_cmd = cmd
        if math.isfinite(t):
            self.forecast.record(float(t), cmd)

    def _stop(self, ref: Twist2D, reason: str, status: Status = Status.RUNNING,
              debug: DebugInfo | None = None) -> Decision:
        return Decision(brake(self.limits, ref), status, reason, debug or DebugInfo())

    def _shielded_stop(self, frame: TrackFrame, pose: Pose2D, ref: Twist2D, reason: str,
                       status: Status = Status.RUNNING,
                       debug: DebugInfo | None = None) -> Decision:
        """
        Brake through the stopping shield, when there is a scan to check it against.

        The hardest brake releases the turn too: a robot turning clear of a wall at speed (an
        evasion) that found no admissible position would brake straight into it (mix_4 seed 1,
        at 2 m/s with the wall in view); the shield keeps the turn it needs.
        """
        cmd = self._shielded(brake(self.limits, ref), frame, pose, ref, self.config.shield_margin)
        return Decision(cmd, status, reason, debug or DebugInfo())

    def _step(self, scan: Scan, pose: Pose2D, ref: Twist2D, t: float) -> Decision:
        if self.goal is None:
            return self._stop(ref, 'no goal')
        why = inputs.pose_problem(pose) or inputs.time_problem(t, self._last_t)
        if why:
            if why.startswith('time went backwards'):
                self.tracker.reset()
                self.forecast.reset()
                self._last_t = t
            return self._stop(ref, why)
        dt = t - self._last_t if self._last_t is not None else self.limits.control_period
        if inputs.pose_jumped(pose, self._last_pose, dt, self.limits.max_v,
                              self.config.max_pose_jump):
            self.tracker.reset()
            self.memory = None
            self._prev_points = np.zeros((0, 2))
        self._last_t, self._last_pose = t, pose
        if self._start is None:
            self._start = (pose.x, pose.y)
        # the decisions plan from where the base will be when this command takes effect
        # (latency.py; the measured state when the base has no delay)
        ahead, ref = self.forecast.forecast(pose, ref, t)
        goal_distance = ahead.distance_to(self.goal.x, self.goal.y)  # eq. 10
        if goal_distance <= self._arrival():
            return self._stop(ref, 'goal reached', Status.REACHED)
        bad = scan_problem(scan)
        if bad:
            self.tracker.reset()
            return self._stop(ref, f'bad scan: {bad}')
        self.tracker.update(scan, pose, t)  # the scan was taken where the robot is now
        self._rear_seen = scan_sees_rear(scan)
        frame = shifted_frame(self.tracker.frame, self.forecast.delay)
        return self._decide(frame, ahead, ref, t, goal_distance)

    # -- the decision layers --
    def _decide(self, frame: TrackFrame, pose: Pose2D, ref: Twist2D, t: float,
                goal_distance: float) -> Decision:
        cfg, lim = self.config, self.limits
        # impatient (patience.py: held `patience` s among movers seen making way), every layer
        # but the chosen move's check sees the movers as they stand; that check keeps their
        # predictions (`predicted`)
        predicted = frame
        centre = np.array([pose.x, pose.y])
        self.patience.count(t, self._held)
        if cfg.patience > 0.0:
            self.give_way.observe(frame, centre, lim.radius, t)
        if self.give_way.seen and self.patience.impatient(t):
            frame = reactive_frame(frame)
        self._held = False
        goal = np.array([self.goal.x, self.goal.y])
        seg = frame.segments
        static_xy = seg.xy[~frame.point_dynamic] if seg.xy.shape[0] else seg.xy
        reading = self._circles(seg.xy, centre)
        self._remember(frame)
        goal_heading = math.atan2(goal[1] - centre[1], goal[0] - centre[0])  # eq. 9
        cands = build_candidates(cfg, centre, pose.theta, goal_heading, static_xy, lim.radius,
                                 lim.max_v, goal_distance - 0.8 * self._arrival(),
                                 sweep_polygon(lim), lim.control_period)
        clear = evaluate_dynamic(cfg, lim, cands, centre, pose.theta, max(ref.v, 0.0), frame)
        admissible = cands.static_ok & (clear >= cfg.dynamic_margin)
        failed = self._goal_blocked(static_xy, goal, goal_distance, t)
        if failed:
            return self._shielded_stop(frame, pose, ref, failed, Status.FAILED, build_debug(
                cfg.speed_levels, 'failed', frame, cands, admissible, None, None))
        mode, best, score = self._choose(cands, admissible, frame, centre, goal, goal_heading,
                                         static_xy, t)
        if best is None or not admissible[:-1].any():  # Fig. 6 'new position found?' no
            return self._no_admissible(frame, pose, ref, t, goal, static_xy,
                                       (cands, admissible, score, reading))
        debug = build_debug(cfg.speed_levels, mode, frame, cands, admissible, score, best,
                            reading)
        self._blocked_since = None
        heading, speed = float(cands.heading[best]), float(cands.speed[best])
        self._prev_heading = heading if speed > 0.0 else self._prev_heading
        cmd = self._command(frame, pose, ref, heading, speed, static_xy, goal_distance)
        meets = self._meets(predicted, pose, ref, cmd) if self._threat_near(predicted, pose) \
            else math.inf
        if meets < cfg.evade_trigger:
            # the chosen move, driven on the robot's dynamics, meets a moving obstacle soon:
            # take the evasive manoeuvre if it meets it clearly later (our addition; the fan
            # is rolled out only now, its verdict on `cmd` is `meets`)
            ev = self._evasion(predicted, pose, ref, goal, static_xy, preferred=cmd)
            if ev.ttc > meets + 0.3:
                self._held = True
                return Decision(self._shielded(ev.cmd, frame, pose, ref, cfg.min_margin),
                                Status.RUNNING, 'evading: the chosen move meets an obstacle',
                                dataclasses.replace(debug, mode='evade'))
        return Decision(self._shielded(cmd, frame, pose, ref, cfg.shield_margin),
                        Status.RUNNING, '', debug)

    def _threat_near(self, frame: TrackFrame, pose: Pose2D) -> bool:
        """Return a moving obstacle predicted within reach of the robot over `evade_trigger`."""
        cfg, lim = self.config, self.limits
        if frame.dyn_future.shape[0] == 0 or cfg.evade_trigger <= 0.0:
            return False
        f = frame.dyn_future[:, :max(1, int(round(cfg.evade_trigger / cfg.prediction_dt)))]
        d = np.hypot(f[..., 0] - pose.x, f[..., 1] - pose.y)
        reach = lim.max_v * cfg.evade_trigger + lim.radius + 0.2
        return bool(np.any(d - frame.dyn_radius[:, None] * cfg.obstacle_inflation < reach))

    def _shielded(self, cmd: Twist2D, frame: TrackFrame, pose: Pose2D, ref: Twist2D,
                  margin: float) -> Twist2D:
        """
        Return the stopping shield (evasion.py) over every point in view.

        Moving ones' included.
        """
        contact = StaticContact(frame.segments.xy, self.limits)
        return shield(cmd, pose, ref, self._moves(ref), contact, margin)[0]

    def _moves(self, ref: Twist2D) -> RobotLimits:
        """Return the limits of the evasive fan and the shield: no reverse into a blind rear."""
        return motion_limits(self.limits, self._rear_seen, ref.v)

    def _no_admissible(self, frame: TrackFrame, pose: Pose2D, ref: Twist2D, t: float,
                       goal: np.ndarray, static_xy: np.ndarray, parts) -> Decision:
        """
        Stop and report failure when no new position is found (Fig. 6), or evade.

        Fig. 6 'new position found? no': stop and report failure when it lasts, unless a moving
        obstacle would come within `dynamic_margin` of the stopped robot: then the evasive
        manoeuvre (our addition). With contact within `min_margin` as the threat instead, a robot
        that an obstacle would pass by a few centimetres flips between braking and evading, never
        fast enough to get away (departure 24).
        """
        cfg = self.config
        cmd, ttc, threatened, _ = self._evasion(frame, pose, ref, goal, static_xy,
                                                threat_margin=cfg.dynamic_margin)
        cands, admissible, score, reading = parts
        if threatened:
            self._held = True
            self._blocked_since = None
            debug = build_debug(cfg.speed_levels, 'evade', frame, cands, admissible, score,
                                None, reading)
            # evading, the shield keeps the margin the manoeuvre was chosen with
            return Decision(self._shielded(cmd, frame, pose, ref, cfg.min_margin),
                            Status.RUNNING, f'evading (first predicted contact in {ttc:.1f} s)',
                            debug)
        debug = build_debug(cfg.speed_levels, 'failure', frame, cands, admissible, score, None,
                            reading)
        if self._blocked_since is None:
            self._blocked_since = t
        waited = t - self._blocked_since
        if waited >= cfg.fail_after:
            return self._shielded_stop(frame, pose, ref,
                                       f'no admissible position for {waited:.1f} s',
                                       Status.FAILED, debug)
        return self._shielded_stop(frame, pose, ref, 'waiting: no admissible position',
                                   debug=debug)

    def _meets(self, frame: TrackFrame, pose: Pose2D, ref: Twist2D, cmd: Twist2D) -> float:
        """[s] When `cmd`, held, first meets a moving obstacle (the fan's own test of it)."""
        cfg = self.config
        return held_contact(pose, ref, self.limits, cmd, frame.dyn_future,
                            self._contact_radius(frame), frame.times, cfg.evade_horizon,
                            cfg.min_margin)

    def _contact_radius(self, frame: TrackFrame) -> np.ndarray:
        """[m] Moving obstacles' radii (inflated) plus the robot's, as the fan sees them."""
        return frame.dyn_radius * self.config.obstacle_inflation + self.limits.radius

    def _evasion(self, frame: TrackFrame, pose: Pose2D, ref: Twist2D, goal: np.ndarray,
                 static_xy: np.ndarray, preferred: Twist2D | None = None,
                 threat_margin: float | None = None):
        """Return the evasive fan (evasion.py) against the plainly predicted moving obstacles."""
        cfg, lim = self.config, self.limits
        return evasive_command(pose, ref, self._moves(ref), StaticContact(static_xy, lim),
                               frame.dyn_future,
                               self._contact_radius(frame), frame.times, goal,
                               cfg.evade_horizon, cfg.min_margin,
                               (cfg.evade_speeds, cfg.evade_turns), preferred, threat_margin)

    def _command(self, frame: TrackFrame, pose: Pose2D, ref: Twist2D, heading: float,
                 speed: float, static_xy, goal_distance: float) -> Twist2D:
        """Navigate (Fig. 6): the (v, omega) toward the chosen heading, with the braking rule."""
        cfg, lim = self.config, self.limits
        centre = np.array([pose.x, pose.y])
        # braking room along the current heading, the chosen one and halfway (the robot turns
        # while it drives, so its path lies between them)
        between = pose.theta + 0.5 * wrap_angle(heading - pose.theta)
        ahead = braking_room(cfg, lim, frame, static_xy, centre,
                             np.array([pose.theta, between, heading]))
        near = clearance(frame.segments.xy, centre) - lim.radius if lim.shape != 'polygon' \
            else StaticContact(frame.segments.xy, lim).clearance(
                np.array([[pose.x, pose.y, pose.theta]]), 1.0)[0]
        return velocity_command(cfg, lim, pose.theta, heading, speed, ref, ahead, near,
                                goal_distance - 0.5 * self._arrival())

    def _arrival(self) -> float:
        """
        Return the distance to the goal [m] at which the robot has arrived.

        That is `arrival_share` of the goal's tolerance: odometry drifts, so where it puts the
        tolerance's edge the robot may be outside it; aiming for the centre leaves the drift
        the whole tolerance.
        """
        return self.config.arrival_share * self.goal.tolerance

    def _choose(self, cands, admissible, frame, centre, goal, goal_heading, static_xy, t):
        """Goal seeking when the way to the goal is free, else the priority ranking."""
        cfg, lim = self.config, self.limits
        blocked_memory = self._memory_blocks(centre, goal)
        goal_idx = cfg.n_headings * cfg.speed_levels  # goal heading at top speed
        d_goal = float(np.hypot(*(goal - centre)))
        if (admissible[goal_idx] and not blocked_memory
                and footprint_free_distance(lim, static_xy, centre, np.array([goal_heading]),
                                            cfg.safety_margin, d_goal)[0] >= d_goal - 1e-6
                and not crosses_predictions(cfg, lim, frame, centre, goal)):
            self.patience.gained(d_goal, t)
            return 'goal_seeking', goal_idx, None
        # the field ranks where remembered walls cut the line, and everywhere once the robot
        # has stalled: the straight line led it into a minimum the field has marked since
        field = blocked_memory or self._stalled()
        if field:
            self.memory.refresh(t, cfg.replan_period, cfg.memory_hits, cfg.memory_inflation,
                                cfg.memory_soft)
            # only the admissible candidates are ranked (the others' score is inf); with
            # patience, those the static obstacles leave, for the test of being held
            ranked = cands.static_ok if cfg.patience > 0.0 else admissible
            dist = self.memory.distance_to_goal(np.vstack((centre, cands.end)),
                                                np.append(True, ranked))
        else:  # eq. 15 on the closest point of each step (a step may pass the goal)
            dist = np.append(np.hypot(*(centre - goal)),
                             segment_distance(centre, cands.end, goal))
        self._watch_progress(float(dist[0]), centre, t, field)
        score = self._score(cands, dist[1:] - dist[0], frame, centre, goal)
        if cfg.patience > 0.0:  # held by the movers: the best move the static obstacles leave
            free = np.where(cands.static_ok, score, np.inf)  # fails the dynamic test
            self._held = bool(np.isfinite(free).any() and not admissible[int(np.argmin(free))])
        score = np.where(admissible, score, np.inf)
        if not np.any(np.isfinite(score)):
            return 'no_admissible', None, score
        return ('escape' if field else 'priority'), int(np.argmin(score)), score

    def _stalled(self) -> bool:
        """
        Return whether the progress memory has marked a place in this run.

        Ranked by the straight line, a robot in front of a passage the grid holds open but its
        footprint does not fit went back to it whenever the remembered walls stopped cutting
        the line (a gap of two cells seen from a few centimetres aside), and its marks, which
        only the field reads, never pushed it away: it stood there until judged stuck.
        """
        return self.memory is not None and self.memory.stalls > 0

    def _watch_progress(self, dist: float, centre: np.ndarray, t: float, field: bool) -> None:
        """Progress memory: no gain in distance-to-goal for `stall_time` marks the place."""
        cfg = self.config
        self.patience.gained(dist, t)
        if self._best is None or dist < self._best[0] - cfg.stall_progress:
            self._best = (dist, t)
            return
        if t - self._best[1] >= cfg.stall_time and self.memory is not None:
            self.memory.mark_stall((float(centre[0]), float(centre[1])), cfg.stall_radius,
                                   cfg.stall_cost)
            self._best = (dist, t)

    def _score(self, cands, progress, frame, centre, goal) -> np.ndarray:
        """Priorities 1-3 and commitment as one score (lower is better)."""
        cfg = self.config
        traj = trajectory_penalty(centre, cands.end, frame.dyn_future, frame.dyn_radius,
                                  self.limits.radius, cfg.trajectory_sigma)
        start = np.asarray(self._start)
        path = goal - start
        norm = max(float(np.hypot(*path)), 1e-9)
        lateral = np.abs((cands.end - start) @ np.array([-path[1], path[0]]) / norm)
        turn = 0.0
        if self._prev_heading is not None:
            turn = np.abs(wrap_angles(cands.heading - self._prev_heading))
        return (progress + cfg.w_trajectory * traj + cfg.w_path * lateral
                + cfg.w_turn * turn
                + cfg.w_narrow * cands.narrow * cands.length / max(cands.length.max(), 1e-9))

    # -- helpers --
    def _circles(self, xy: np.ndarray, centre: np.ndarray):
        """
        Read the sensing circles (eqs. 11-13) on this scan and on the previous one.

        The previous scan is brought into this frame (both are in the odometry frame); the result
        is a CircleReading built when the debug is read (debug.Deferred): the reading does not
        drive the decisions (docs/mld.md, departure 3).
        """
        before, self._prev_points = self._prev_points, xy
        return functools.partial(_circle_reading, before, xy, (float(centre[0]),
                                                               float(centre[1])), self.config)

    def _remember(self, frame: TrackFrame) -> None:
        """Fold the settled static surfaces of this scan into the memory (escape.py)."""
        cfg = self.config
        seg = frame.segments
        label = np.where(frame.point_settled, seg.label, -1)
        walls = surface_samples(seg.xy[frame.point_settled], label[frame.point_settled],
                                0.5 * cfg.memory_cell, 0.6)
        if self.memory is None:
            self.memory = ScanMemory(self._start, (self.goal.x, self.goal.y), cfg.memory_cell,
                                     cfg.memory_padding, cfg.memory_max_cells)
        pts = frame.points
        every = max(1, len(pts.free_angles) // 120)  # clear along ~120 beams
        self.memory.update(walls, pts.origin, pts.free_angles[::every],
                           pts.free_ranges[::every],
                           cfg.memory_hits)

    def _memory_blocks(self, centre: np.ndarray, goal: np.ndarray) -> bool:
        return self.memory is not None and self.memory.blocked_line(
            centre, goal, self.config.memory_hits, self.limits.disc_radius)

    def _goal_blocked(self, static_xy, goal, goal_distance, t) -> str:
        """FAILED when static points cover the goal for `goal_blocked_after` seconds."""
        cfg = self.config
        inside = goal_distance < cfg.sensing_radius and static_xy.shape[0] > 0 and bool(
            np.any(np.hypot(*(static_xy - goal).T) < 0.5 * self.limits.footprint_side))
        if not inside:
            self._goal_hidden_since = None
            return ''
        if self._goal_hidden_since is None:
            self._goal_hidden_since = t
        if t - self._goal_hidden_since >= cfg.goal_blocked_after:
            return 'goal inside an obstacle'
        return ''


def _circle_reading(before: np.ndarray, now: np.ndarray, centre: tuple[float, float],
                    cfg: MLDConfig):
    """Return the sensing circles' counts (eqs. 12-13) at t and t + T, and their verdict."""
    counts = [circle_counts(xy, centre, cfg.circle_radii, cfg.circle_samples)
              for xy in (before, now)]
    return compare_counts(*counts, cfg.circle_change_tolerance)
