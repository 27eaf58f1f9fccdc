"""The scripted scenario of a preview: per-frame inputs by semantic (the manifest's names).

Wind turns through `turn` degrees over the clip and gusts every 1.6 s; walkers cross the scene
along its lanes, one lane each, in the clip's duration; shots hit the scene's shot points at set
times. Shot hit times go in `shot_position.w` (the standard semantic); an effect whose
`shot_position` says `w unused` (the thesis's shot) gets what the thesis's driver did instead:
the shot's strength fades on the CPU after the hit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .scenes import Scene

FAR = np.array([1000.0, -1000.0, 1000.0, 0.0])  # an unused player or shot slot: out of reach
WIND_SPEED = 2.0  # wind.w, kept steady (docs/precision.md: a changing w.w shifts the phase)
SHOT_STRENGTH = 0.15
SHOT_FADE = 3.0  # per second, for effects whose shot_position has no hit time


@dataclass
class Scenario:
    frames: int = 48
    fps: float = 16.0
    start: float = 0.0  # time of the first frame (s)
    wind: float = 1.0  # times the scene's wind strength
    turn: float = 60.0  # degrees the wind turns over the clip
    gust: float = 0.6  # gust amplitude (fraction of the strength)
    players: int | None = None  # walkers (default: the scene's, 2; at most the variant's slots)
    shots: list[float] | None = None  # hit times, seconds after `start` (default: 20 %, 55 %)
    markers: bool = True  # draw the walkers
    params: dict[str, float] = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return self.frames / self.fps

    def times(self) -> np.ndarray:
        return self.start + np.arange(self.frames) / self.fps

    def shot_times(self) -> list[float]:
        if self.shots is not None:
            return sorted(self.start + s for s in self.shots)
        return [self.start + 0.2 * self.duration, self.start + 0.55 * self.duration]

    def wind_at(self, t: float, scene: Scene) -> np.ndarray:
        tau = t - self.start
        angle = math.radians(scene.wind_dir + self.turn * (tau / max(self.duration, 1e-6) - 0.5))
        pulse = 0.5 - 0.5 * math.cos(2 * math.pi * tau / 1.6)
        strength = scene.wind * self.wind * (1 - 0.5 * self.gust + self.gust * pulse)
        return np.array([math.cos(angle) * strength, 0.0, math.sin(angle) * strength, WIND_SPEED])

    def walkers(self, slots: int, scene: Scene) -> int:
        wanted = scene.players if self.players is None else self.players
        return max(0, min(wanted, slots, lanes(scene)))

    def players_at(self, t: float, slots: int, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
        """player_position and player_movement arrays (slots x vec4)."""
        pos, mov = np.tile(FAR, (slots, 1)), np.zeros((slots, 4))
        k = (t - self.start) / max(self.duration, 1e-6)
        for i in range(self.walkers(slots, scene)):
            if scene.player_paths:
                pos[i, :3], mov[i, :3] = _on_path(scene.player_paths[i], t - self.start)
                continue
            (ax, az), (bx, bz) = scene.player_lanes[i]
            a, b = np.array([ax, 0.0, az]), np.array([bx, 0.0, bz])
            pos[i, :3] = a + (b - a) * k
            mov[i, :3] = (b - a) / max(self.duration, 1e-6)
        return pos, mov

    def delta_time(self) -> float:
        """The frame time the drivers pass (`@delta_time`): one frame at `fps`."""
        return 1.0 / self.fps

    def shots_at(
        self, t: float, slots: int, scene: Scene, hit_time: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """shot_position and shot_vector arrays (slots x vec4); slots are reused in turn, as the
        engine drivers do."""
        pos, vec = np.tile(FAR, (slots, 1)), np.zeros((slots, 4))
        if slots == 0 or not scene.shot_points:
            return pos, vec
        direction = np.asarray(scene.shot_direction, float)
        for k, th in enumerate(self.shot_times()):
            if th > t:
                continue  # a driver sets a shot when it hits
            slot = k % slots
            point = scene.shot_points[k % len(scene.shot_points)]
            if hit_time:
                pos[slot] = [*point, th]
                vec[slot] = [*direction, SHOT_STRENGTH]
            else:
                pos[slot] = [*point, 0.0]
                vec[slot] = [*direction, SHOT_STRENGTH * math.exp(-SHOT_FADE * (t - th))]
        return pos, vec

    def holes_at(self, t: float, slots: int, scene: Scene) -> tuple[np.ndarray, np.ndarray]:
        """hole_position and hole_direction arrays (slots x vec4) of the shots that have hit by
        `t`, in the mesh's rest space (the preview draws it with the identity model matrix),
        radius HOLE_RADIUS, the oldest replaced as the drivers' ring does; empty slots zero."""
        pos, vec = np.zeros((slots, 4)), np.zeros((slots, 4))
        if slots == 0 or not scene.shot_points:
            return pos, vec
        direction = np.asarray(scene.shot_direction, float)
        direction = direction / max(float(np.linalg.norm(direction)), 1e-12)
        for k, th in enumerate(self.shot_times()):
            if th > t:
                continue
            point = scene.shot_points[k % len(scene.shot_points)]
            pos[k % slots] = [*point, HOLE_RADIUS]
            vec[k % slots] = [*direction, th]
        return pos, vec


HOLE_RADIUS = 0.03  # m: the preview's bullet holes (issue 26)


def lanes(scene: Scene) -> int:
    """How many players the scene can move: its lanes, or its scripted paths."""
    return len(scene.player_paths) or len(scene.player_lanes)


def _on_path(keys: list[tuple[float, float, float, float]], tau: float):
    """Position and velocity (m/s) at `tau` s along keyframes (time, x, y, z): straight from
    one to the next, still before the first and after the last."""
    times = [k[0] for k in keys]
    points = np.array([k[1:] for k in keys], float)
    for k in range(len(keys) - 1):
        t0, t1 = times[k], times[k + 1]
        if t0 <= tau < t1:
            v = (points[k + 1] - points[k]) / (t1 - t0)
            return points[k] + v * (tau - t0), v
    return (points[0] if tau < times[0] else points[-1]), np.zeros(3)
