"""RRT and PRM (the paper's baselines, after Vega et al. 2019) through OMPL, replanning around the
people the robot sees, the path followed by pure pursuit (``pursuit.py``).

Both plan a geometric path in R^2 (the scenario's arena, padded by the start/goal jitter) from
the robot to the goal. A point is free (``FreeSpace``) when the robot's disc plus ``margin``
clears the static obstacles (a clearance grid of the map, read conservatively) and every
pedestrian seen now, each a disc of ``crowd.radius + robot.radius + margin`` swept along its last
observed velocity for ``sweep`` seconds (0: standing discs, as Vega et al.; the sweep keeps plans
off where people are walking to and cuts the replans a moving disc forces). A disc that holds the
robot or the goal is shrunk to just exclude it, so that a plan can start and end.

Replanning: every ``replan_every`` seconds, and as soon as the path's next ``horizon`` metres are
no longer free; a periodic replan replaces a path still free only when shorter than what is left
of it (replanned from scratch, sampling planners otherwise swap between equally good detours and
dither). A failed plan keeps the last path while it stays free; with none the robot stops and
turns towards the goal until the next replan. Paths are shortened by greedy string pulling
(``_simplified``) and followed by pure pursuit.

- ``RRTPlanner``: OMPL's RRT from scratch at every replan (one planner object per episode), within
  ``time_budget`` seconds.
- ``PRMPlanner``: OMPL's PRM grows a roadmap of the static map once (``milestones`` vertices, built
  from ``seed``, cached per map); at each replan the roadmap's edges are re-checked against the
  people seen (exact segment-to-disc distances, vectorised), start and goal joined to their
  ``neighbours`` nearest free milestones, and the shortest path found by Dijkstra. OMPL's own PRM query could not be used as is: it trusts the validity of edges
  it checked once, and the people move.

Seeding: OMPL draws every random generator's seed from one global sequence (``ompl.util.RNG``);
``reset`` sets it from the episode's seed (``env.np_random_seed``) and then builds that episode's
OMPL objects, so an episode repeats exactly whenever each RRT solve ends by finding its path
(which is the rule; a solve cut by the time budget depends on the machine's speed). The PRM
roadmap is a fixed function of ``seed`` and the map.

OMPL is imported lazily (``pip install '.[nav]'`` pins ``ompl==2.0.1``): the rest of the navigation
package works without it. Its 2.x Python API: validity checkers are plain callables, states come
from ``space.allocState()``.
"""
from __future__ import annotations

import contextlib
import functools
import heapq
import math
import time

import numpy as np

from ewarenet.navigation.geometry import distance_to_segments, inside_polygons, length, polygon_segments
from ewarenet.navigation.planners import observed_people
from ewarenet.navigation.pursuit import PurePursuit


def _ompl():
    try:
        from ompl import base, geometric, util
    except ImportError as ex:                       # pragma: no cover - depends on the install
        raise ImportError("RRTPlanner / PRMPlanner need OMPL: pip install '.[nav]' (ompl==2.0.1)") from ex
    return base, geometric, util


@contextlib.contextmanager
def _quiet(util):
    """OMPL's log off while we call it: it reports every solve, and re-seeding its generator
    mid-process (what makes each episode repeatable) logs an error that does not apply here."""
    util.noOutputHandler()
    try:
        yield
    finally:
        util.restorePreviousOutputHandler()


@functools.lru_cache(maxsize=8)
def clearance_grid(bounds: tuple, obstacles: tuple, resolution: float) -> np.ndarray:
    """(nx, ny) distance from each cell centre (``bounds[:2] + (i + 1/2) * resolution``) to the nearest
    obstacle edge, 0 inside an obstacle; cached per map (scenarios repeat over episodes)."""
    x0, y0, x1, y1 = bounds
    nx, ny = int(math.ceil((x1 - x0) / resolution)), int(math.ceil((y1 - y0) / resolution))
    xs, ys = x0 + (np.arange(nx) + 0.5) * resolution, y0 + (np.arange(ny) + 0.5) * resolution
    pts = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    segments = polygon_segments(obstacles)
    out = np.empty(len(pts))
    for k in range(0, len(pts), 20000):                           # bounded memory: (chunk, S, 2)
        out[k:k + 20000] = distance_to_segments(pts[k:k + 20000], segments)
    out[inside_polygons(pts, obstacles)] = 0.0
    return out.reshape(nx, ny)



def _plane_space(base, bounds, validity, check_step: float):
    """OMPL's R^2 over ``bounds`` (x0, y0, x1, y1) with ``validity`` as its state checker, checked
    every ``check_step`` metres along motions: ``(state space, space information)``, set up."""
    rv = base.RealVectorStateSpace(2)
    b = base.RealVectorBounds(2)
    for k, (lo, hi) in enumerate(((bounds[0], bounds[2]), (bounds[1], bounds[3]))):
        b.setLow(k, lo)
        b.setHigh(k, hi)
    rv.setBounds(b)
    si = base.SpaceInformation(rv)
    si.setStateValidityChecker(validity)
    si.setStateValidityCheckingResolution(check_step / rv.getMaximumExtent())
    si.setup()
    return rv, si

class FreeSpace:
    """Where the robot's centre may be: inside ``bounds``, ``need = radius + margin`` clear of the
    static obstacles, outside every pedestrian disc. Called with one OMPL state (the validity
    checker: plain Python on floats, the cheapest per call) or asked about many points (``free``)."""

    def __init__(self, scenario, margin: float, resolution: float, bounds: tuple):
        r = scenario.robot
        self.bounds, self.resolution = bounds, resolution
        self.need0 = r.radius + margin
        self.person = scenario.crowd.radius + r.radius + margin
        self.obstacles = scenario.obstacles
        if self.obstacles:
            grid = clearance_grid(bounds, scenario.obstacles, resolution)
            # nearest-centre lookup is off by at most half a cell's diagonal: take it off once
            self.grid = grid - resolution * math.sqrt(0.5)
            self.cells = self.grid.ravel().tolist()
            self.nx, self.ny = grid.shape
        self.escape = 2 * margin + 0.1         # m around start / goal where a relaxed need holds
        self._ends: list[tuple[float, float, float]] = []
        self.people = np.zeros((0, 2))
        self.radii = np.zeros(0)
        self._discs: list[tuple[float, float, float]] = []

    def static_clearance(self, points) -> np.ndarray:
        """(Q,) grid clearance minus ``need``-free slack: >= need where free of the map."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        x0, y0, x1, y1 = self.bounds
        inside = (p[:, 0] >= x0) & (p[:, 0] < x1) & (p[:, 1] >= y0) & (p[:, 1] < y1)
        if not self.obstacles:
            return np.where(inside, np.inf, -np.inf)
        i = np.clip(((p[:, 0] - x0) / self.resolution).astype(int), 0, self.nx - 1)
        j = np.clip(((p[:, 1] - y0) / self.resolution).astype(int), 0, self.ny - 1)
        return np.where(inside, self.grid[i, j], -np.inf)

    def set_people(self, people, start, goal) -> None:
        """The pedestrians seen now (world, (k, 2)); discs and the static need relaxed just enough
        that ``start`` and ``goal`` are free (a plan must be able to leave and arrive). The static
        need is relaxed only within ``escape`` of them: relaxed everywhere, each replan would let
        the path hug the obstacle a little closer than the last, down to contact."""
        self.people = np.asarray(people, dtype=float).reshape(-1, 2)
        ends = np.array([start, goal], dtype=float)
        d = length(self.people[:, None] - ends[None]).min(axis=1) if len(self.people) else np.zeros(0)
        self.radii = np.minimum(self.person, d - 1e-3)
        self._discs = [(x, y, r * r) for (x, y), r in zip(self.people.tolist(), self.radii.tolist())]
        near = self.static_clearance(ends) - 1e-3
        self._ends = [(x, y, c) for (x, y), c in zip(ends.tolist(), near.tolist()) if c < self.need0]

    def __call__(self, state) -> bool:
        x, y = state[0], state[1]
        x0, y0, x1, y1 = self.bounds
        if not (x0 <= x < x1 and y0 <= y < y1):
            return False
        if self.obstacles:
            i, j = int((x - x0) / self.resolution), int((y - y0) / self.resolution)
            c = self.cells[min(i, self.nx - 1) * self.ny + min(j, self.ny - 1)]
            if c < self.need0 and not any(c >= ce and (x - ex) ** 2 + (y - ey) ** 2 < self.escape ** 2
                                          for ex, ey, ce in self._ends):
                return False
        for px, py, r2 in self._discs:
            if (x - px) ** 2 + (y - py) ** 2 < r2:
                return False
        return True

    def free(self, points) -> np.ndarray:
        """(Q,) the validity checker over many points at once."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        c = self.static_clearance(p)
        ok = c >= self.need0
        for ex, ey, ce in self._ends:
            ok |= (c >= ce) & ((p[:, 0] - ex) ** 2 + (p[:, 1] - ey) ** 2 < self.escape ** 2)
        if len(self.people):
            ok &= (length(p[:, None] - self.people[None]) >= self.radii[None]).all(axis=1)
        return ok

    def segments_clear_of_people(self, a, b) -> np.ndarray:
        """(E,) True where segment ``a[e] -> b[e]`` misses every pedestrian disc (exact; x and y
        as separate (E, P) arrays: reductions over a trailing axis of 2 cost more)."""
        if not len(self.people):
            return np.ones(len(a), bool)
        abx, aby = (b[:, 0] - a[:, 0])[:, None], (b[:, 1] - a[:, 1])[:, None]
        apx, apy = self.people[None, :, 0] - a[:, :1], self.people[None, :, 1] - a[:, 1:]
        t = np.clip((apx * abx + apy * aby) / np.maximum(abx * abx + aby * aby, 1e-12), 0.0, 1.0)
        dx, dy = apx - t * abx, apy - t * aby
        return (dx * dx + dy * dy >= self.radii[None] ** 2).all(axis=1)


def resample(path: np.ndarray, step: float) -> np.ndarray:
    """Points along a polyline no more than ``step`` apart, its vertices included."""
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        n = max(1, int(math.ceil(math.hypot(*(b - a)) / step)))
        out.append(a + np.linspace(0, 1, n + 1)[1:, None] * (b - a))
    return np.concatenate(out)


class _Replanning:
    """What RRT and PRM share: the OMPL space, replanning schedule, simplification, pursuit.

    Keywords: ``replan_every`` (s between periodic replans), ``margin`` (m kept beyond touching,
    from obstacles and people), ``lookahead`` (m, pure pursuit's), ``horizon`` (m of path re-checked
    every step), ``check_step`` (m between checked points along a motion), ``resolution`` (m, the
    clearance grid's cell), ``sweep`` (s a person's disc is swept along its velocity; 0: as it
    stands), ``simplify`` (string pulling on or off), ``seed`` (mixed with the episode's)."""

    def __init__(self, replan_every: float = 0.5, margin: float = 0.15, lookahead: float = 0.6,
                 horizon: float = 3.0, check_step: float = 0.05, resolution: float = 0.05,
                 sweep: float = 0.0, simplify: bool = True, seed: int = 0):
        for key, value in (("replan_every", replan_every), ("lookahead", lookahead),
                           ("horizon", horizon), ("check_step", check_step), ("resolution", resolution)):
            if not value > 0:
                raise ValueError(f"{type(self).__name__}: {key} must be positive, got {value!r}")
        if margin < 0 or sweep < 0:
            raise ValueError(f"{type(self).__name__}: margin and sweep must be >= 0, got {margin!r}, {sweep!r}")
        self.replan_every, self.margin = replan_every, margin
        self.lookahead, self.horizon, self.check_step = lookahead, horizon, check_step
        self.resolution, self.sweep, self.simplify, self.seed = resolution, sweep, simplify, seed
        self.path = None

    def reset(self, env) -> None:
        s = env.unwrapped.scenario
        r = s.robot
        base, geometric, util = self._ompl = _ompl()
        pad = r.jitter                                  # start and goal lie within the arena +- jitter
        x0, y0, x1, y1 = s.arena
        bounds = (x0 - pad, y0 - pad, x1 + pad, y1 + pad)
        self.space = FreeSpace(s, self.margin, self.resolution, bounds)
        self.every = max(1, round(self.replan_every / s.dt))
        self.pursuit = PurePursuit(self.lookahead, r.v_max, r.w_max)
        self.w_max, self.dt = r.w_max, s.dt
        episode_seed = getattr(env.unwrapped, "np_random_seed", -1)
        # OMPL ignores seed 0; a different stream per episode seed and per planner seed
        seed = (int(episode_seed) if episode_seed is not None and episode_seed >= 0 else 0) * 1_000_003 + self.seed
        with _quiet(util):
            self._static(s, bounds)                     # PRM's roadmap: seeded on its own
            util.RNG.setSeed(seed % (2**31 - 1) + 1)
            self.rv, self.si = _plane_space(base, bounds, self.space, self.check_step)
            self._episode()
        self.path, self.since = None, math.inf
        self.stats = {"plans": 0, "failures": 0, "plan_seconds": 0.0}

    def _static(self, scenario, bounds) -> None:
        """Per-map preparation (PRM's roadmap)."""

    def _episode(self) -> None:
        """Per-episode OMPL objects, built right after seeding."""

    def _plan(self, start, goal):
        raise NotImplementedError

    def _state(self, xy):
        st = self.rv.allocState()
        st[0], st[1] = float(xy[0]), float(xy[1])
        return st

    def _simplified(self, points: np.ndarray) -> np.ndarray:
        """Greedy shortcutting (string pulling): from each kept vertex jump to the farthest later
        vertex in free sight, checked at ``check_step`` against the map and this replan's people,
        all candidates of a vertex in one vectorised call. Our own rather than OMPL's
        ``PathSimplifier``: that one calls the Python validity checker per state and cost 3-5 ms a
        replan here, this one a fraction of it, for the same lengths on these maps."""
        if not self.simplify or len(points) <= 2:
            return points
        kept, i = [0], 0
        while i < len(points) - 1:
            later = points[i + 1:]
            n = max(2, int(math.ceil(length(later - points[i]).max() / self.check_step)) + 1)
            t = np.linspace(0.0, 1.0, n)
            probes = points[i] + t[None, :, None] * (later - points[i])[:, None]    # (K, n, 2)
            sight = self.space.free(probes.reshape(-1, 2)).reshape(len(later), n).all(axis=1)
            sight[0] = True                                      # the path's own edge, free by its planner
            i = i + 1 + int(np.flatnonzero(sight).max())
            kept.append(i)
        return points[kept]

    def _path_clear(self, xy) -> bool:
        """The path's next ``horizon`` metres (from its point nearest the robot) still free."""
        pts = resample(self.path, self.check_step)
        k = int(np.argmin(length(pts - xy)))
        ahead = pts[k:k + int(self.horizon / self.check_step) + 1]
        return bool(self.space.free(ahead).all())

    def _discs(self, windows) -> np.ndarray:
        """Disc centres for the people seen: each one now and, ``sweep`` > 0, where it walks in
        the next ``sweep`` seconds at its last observed velocity (discs 0.7 of their radius R apart:
        their union holds the swept capsule of radius 0.94 R)."""
        now = windows[:, -1]
        if self.sweep == 0 or windows.shape[1] < 2 or not len(now):
            return now
        ahead = (now - windows[:, -2]) / self.dt * self.sweep
        n = int(math.ceil(length(ahead).max() / (0.7 * self.space.person)))
        return (now[:, None] + np.linspace(0.0, 1.0, n + 1)[None, :, None] * ahead[:, None]).reshape(-1, 2)

    def _left(self, xy) -> float:
        """Length of the path still to drive: to its nearest vertex past the robot, then along it."""
        k = int(np.argmin(length(self.path - xy)))
        return float(np.hypot(*(self.path[min(k + 1, len(self.path) - 1)] - xy)) + _length(self.path[k + 1:]))

    def act(self, observation: dict, info: dict) -> np.ndarray:
        xy, goal = np.asarray(info["robot_xy"], float), np.asarray(info["goal_xy"], float)
        self.space.set_people(self._discs(observed_people(observation, info)), xy, goal)
        blocked = self.path is not None and not self._path_clear(xy)
        if self.since >= self.every or blocked:
            self.since = 0
            path = self._timed_plan(xy, goal)
            if path is not None and (blocked or self.path is None or _length(path) < self._left(xy)):
                self.path = path
                self.pursuit.set_path(path)
            elif blocked:
                self.path = None
        self.since += 1
        if self.path is None:                              # stop, face the goal, wait for a replan
            g = np.asarray(observation["goal"], float)
            return np.array([0.0, np.clip(2.0 * np.arctan2(g[1], g[0]), -self.w_max, self.w_max)], np.float32)
        return self.pursuit.act(xy, float(info["robot_heading"]))

    def _timed_plan(self, start, goal):
        t = time.perf_counter()
        try:
            path = self._plan(start, goal)
        finally:
            self.stats["plan_seconds"] += time.perf_counter() - t
        self.stats["plans"] += 1
        self.stats["failures"] += path is None
        return path


def _length(points) -> float:
    return float(length(np.diff(points, axis=0)).sum()) if len(points) > 1 else 0.0


def _points(path) -> np.ndarray:
    return np.array([(path.getState(i)[0], path.getState(i)[1]) for i in range(path.getStateCount())])


class RRTPlanner(_Replanning):
    """OMPL's RRT (LaValle 1998) replanned from scratch within ``time_budget`` seconds (a solve
    that finds no path by then counts as failed); ``range`` (m, the tree's step; None: OMPL's
    default, a fifth of the space's extent) and ``goal_bias`` (share of samples drawn at the goal)
    are RRT's two knobs. Other keywords: ``_Replanning``'s.

    The budget: solves that succeed took ~1-4 ms here, so 0.02 s cuts none of them on crossing or
    obstacles (the same trajectories as at 0.05 s) and bounds what a hopeless replan costs (a
    blocked corridor: 3.7 ms a step at 0.02 s, 8.5 at 0.05 s)."""

    def __init__(self, time_budget: float = 0.02, range: float | None = 1.5, goal_bias: float = 0.05, **kw):
        super().__init__(**kw)
        if not time_budget > 0 or (range is not None and not range > 0) or not 0 <= goal_bias <= 1:
            raise ValueError(f"RRTPlanner: time_budget must be positive, range positive or None, goal_bias "
                             f"in [0, 1]; got {time_budget!r}, {range!r}, {goal_bias!r}")
        self.time_budget, self.range, self.goal_bias = time_budget, range, goal_bias

    def _episode(self) -> None:
        _, geometric, _ = self._ompl
        self.rrt = geometric.RRT(self.si)
        if self.range is not None:
            self.rrt.setRange(self.range)
        self.rrt.setGoalBias(self.goal_bias)

    def _plan(self, start, goal):
        base, _, util = self._ompl
        pdef = base.ProblemDefinition(self.si)
        pdef.setStartAndGoalStates(self._state(start), self._state(goal), self.check_step)
        with _quiet(util):
            self.rrt.clear()
            self.rrt.setProblemDefinition(pdef)
            self.rrt.setup()
            self.rrt.solve(self.time_budget)
        if not pdef.hasExactSolution():
            return None
        pts = _points(pdef.getSolutionPath())
        pts[-1] = goal
        return self._simplified(pts)


class PRMPlanner(_Replanning):
    """OMPL's PRM (Kavraki et al. 1996) roadmap of the static map (``milestones`` vertices, each
    joined by OMPL to its nearest neighbours), queried per replan around the people seen; start and
    goal join their ``neighbours`` nearest milestones. Other keywords: ``_Replanning``'s."""

    _roadmaps: dict = {}                                   # per map and seed, shared by instances

    def __init__(self, milestones: int = 300, neighbours: int = 10, **kw):
        super().__init__(**kw)
        if milestones < 2 or neighbours < 1:
            raise ValueError(f"PRMPlanner: milestones must be >= 2 and neighbours >= 1, got {milestones}, {neighbours}")
        self.milestones, self.neighbours = milestones, neighbours

    def _static(self, scenario, bounds) -> None:
        key = (bounds, scenario.obstacles, self.space.need0, self.milestones, self.check_step, self.resolution, self.seed)
        if key not in self._roadmaps:
            self._roadmaps[key] = self._build_roadmap(bounds)
        self.nodes, self.edges, self.adjacent = self._roadmaps[key]

    def _build_roadmap(self, bounds):
        base, geometric, util = self._ompl
        util.RNG.setSeed(self.seed % (2**31 - 1) + 1)
        _, si = _plane_space(base, bounds, self.space, self.check_step)     # no people yet: the static map only
        prm = geometric.PRM(si)
        prm.setProblemDefinition(base.ProblemDefinition(si))
        prm.setup()
        # a milestone count, not a time, ends the growth: the roadmap is the same on any machine
        prm.growRoadmapPtc(base.PlannerTerminationCondition(lambda: prm.milestoneCount() >= self.milestones))
        data = base.PlannerData(si)
        prm.getPlannerData(data)
        n = data.numVertices()
        nodes = np.array([(data.getVertex(i).getState()[0], data.getVertex(i).getState()[1]) for i in range(n)])
        edges = np.array(sorted({(min(i, j), max(i, j)) for i in range(n) for j in data.getEdges(i) if i != j}),
                         dtype=int).reshape(-1, 2)
        adjacent = [[] for _ in range(n)]
        for e, (i, j) in enumerate(edges.tolist()):
            adjacent[i].append((j, e))
            adjacent[j].append((i, e))
        return nodes, edges, adjacent

    def _segment_free(self, a, b) -> bool:
        return bool(self.space.free(resample(np.array([a, b]), self.check_step)).all())

    def _plan(self, start, goal):
        if self._segment_free(start, goal):
            return np.array([start, goal])
        nodes, edges = self.nodes, self.edges
        ok_edge = self.space.segments_clear_of_people(nodes[edges[:, 0]], nodes[edges[:, 1]])
        cost = length(nodes[edges[:, 1]] - nodes[edges[:, 0]])
        n = len(nodes)
        links = {}                                          # node -> distance, for start (n) and goal (n + 1)
        for end, tag in ((start, n), (goal, n + 1)):
            d = length(nodes - end)
            joined = [(int(k), float(d[k])) for k in np.argsort(d)[:self.neighbours] if self._segment_free(end, nodes[k])]
            if not joined:
                return None
            links[tag] = dict(joined)
        # Dijkstra from the start over the free edges; the goal reached through its links
        best = {n: 0.0}
        back = {}
        heap = [(0.0, n)]
        while heap:
            dist, u = heapq.heappop(heap)
            if u == n + 1:
                break
            if dist > best.get(u, math.inf):
                continue
            step = (links[n].items() if u == n else
                    [(v, cost[e]) for v, e in self.adjacent[u] if ok_edge[e]]
                    + ([(n + 1, links[n + 1][u])] if u in links[n + 1] else []))
            for v, c in step:
                if dist + c < best.get(v, math.inf):
                    best[v], back[v] = dist + c, u
                    heapq.heappush(heap, (dist + c, v))
        if n + 1 not in back:
            return None
        chain = [n + 1]
        while chain[-1] != n:
            chain.append(back[chain[-1]])
        where = {n: start, n + 1: goal}
        pts = np.array([where[k] if k in where else nodes[k] for k in reversed(chain)], dtype=float)
        return self._simplified(pts)
