"""People safety of the intent-aware planner (issue 19): non-reactive pedestrians who do not step
aside (a crossing one seen from behind, so C_i = 0; one walking straight at the robot; one stepping
out from beside the robot, outside its 180 degree field of view) are not hit, and the robot still
arrives; the safety check's parts (stop contingencies, growing margins, the fallback) and the track
memory do what they say; collisions are told apart by fault."""
import numpy as np
import pytest

from ewarenet.navigation import safety
from ewarenet.navigation.comfort import EMOTIONS
from ewarenet.navigation.fault import collision_fault
from ewarenet.navigation.intent_planner import IntentPlanner
from ewarenet.navigation.metrics import Episode
from ewarenet.navigation.planners import run_episode
from ewarenet.navigation.predictors import ConstantVelocityPredictor, IntentPredictor
from ewarenet.navigation.tracks import TrackMemory
from ewarenet.navigation.world import SocialNavEnv


class Walkers:
    """Non-reactive pedestrians (``crowds.CrowdModel``): pedestrian i stands at ``start[i]`` until
    ``t0[i]`` seconds, then walks at ``velocity[i]`` for ever; it never sees the robot."""

    reacts_to_robot = False

    def __init__(self, start, velocity, t0=None):
        self.start, self.velocity = np.atleast_2d(np.asarray(start, float)), np.atleast_2d(np.asarray(velocity, float))
        self.slots = len(self.start)
        self.t0 = np.zeros(self.slots) if t0 is None else np.asarray(t0, float)
        self.speed_bound = float(np.linalg.norm(self.velocity, axis=1).max()) + 0.1
        self.radius = np.full(self.slots, 0.25)
        self.present = np.ones(self.slots, bool)
        self.emotions = np.full(self.slots, EMOTIONS.index("neutral"))
        self.newcomers = np.zeros(0, int)

    def __len__(self):
        return self.slots

    def start_clearance(self):
        return [(p, 0.25) for p in self.start]

    def at(self, t):
        return self.start + np.maximum(t - self.t0, 0.0)[:, None] * self.velocity

    def reset(self, rng, robot_xy, robot_radius, place):
        self.t, self.past = 0.0, []
        self._place(0.1)

    def _place(self, dt):
        self.pos = self.at(self.t)
        self.vel = np.where((self.t >= self.t0)[:, None], self.velocity, 0.0)
        self.past.append(self.pos.copy())

    def step(self, dt, *ignored):
        self.t += dt
        self._place(dt)

    def history(self, h):
        past = self.past[-h:]
        return np.stack([past[0]] * (h - len(past)) + past)

    def turn(self, slots, emotions):
        self.emotions[slots] = emotions


class SeenFromBehind(ConstantVelocityPredictor):
    """Constant-velocity paths with C_i = 0 for everyone: what the paper's v_g = 0 gives a person
    whose view group is 2 (seen from behind), whatever its emotion."""

    def predict(self, observation):
        f = super().predict(observation)
        f.C = np.zeros(len(f))
        return f


def drive(walkers, planner, start=(-4.0, 0.0), goal=(4.0, 0.0), steps=300, **world):
    env = SocialNavEnv("empty", crowd_model=lambda s: walkers, max_steps=steps,
                       robot={"start": list(start), "goal": list(goal), "jitter": 0.0, **world.pop("robot", {})},
                       reaction={"rate": 0.0}, **world)
    episode, _ = run_episode(env, planner, seed=0)
    d = np.linalg.norm(episode.people_xy - episode.robot_xy[:, None], axis=-1)
    return episode, float(d.min()), env.scenario


def planner(**kw):
    return IntentPlanner(SeenFromBehind(steps=20, step_dt=0.1), **kw)


TOUCH = 0.3 + 0.25          # robot radius + person radius: the world's collision distance


def test_a_crossing_pedestrian_seen_from_behind_is_not_hit():
    # it walks across the robot's path and away from it, to be where the robot is at t = 4.5 s:
    # C_i = 0, no comfort cost at all
    start, velocity = [[-0.85, -4.05]], [[0.3, 0.9]]
    episode, least, _ = drive(Walkers(start, velocity), planner())
    assert episode.outcome == "success"
    assert least > TOUCH + 0.1
    # the comfort-free planner before issue 19 (a 5 cm margin on the forecast's centres) passes closer
    _, old, _ = drive(Walkers(start, velocity), planner(safety=False, people_margin=0.05))
    assert least > old + 0.1


def test_a_pedestrian_walking_straight_at_the_robot_is_not_hit():
    walkers = Walkers([[4.0, 0.0]], [[-1.2, 0.0]])
    episode, least, _ = drive(walkers, planner(), goal=(6.0, 0.0))
    assert episode.outcome == "success"
    assert least > TOUCH + 0.1            # the planner before issue 19 swerved at the last moment: 0.05 m to spare


def test_a_pedestrian_stepping_out_from_beside_the_robot_is_not_hit():
    # abeam on the robot's right, outside the 180 degree field of view, then cutting across its path
    # from behind the robot's lateral line: seen only when it steps out, 0.75 m away
    walkers = Walkers([[-4.3, -1.5]], [[1.2, 0.5]], t0=[0.0])
    episode, least, _ = drive(walkers, planner(), steps=300)
    assert episode.outcome == "success", episode.outcome
    assert least > TOUCH + 0.08           # before issue 19: 0.05 m to spare


def test_the_robot_waits_rather_than_entering_a_stream_it_cannot_cross():
    # a wall of people walking across the robot's path, shoulder to shoulder for 6 s: it must not drive into them
    ys = np.arange(12) * -0.5 - 1.0
    walkers = Walkers(np.stack([np.zeros(12), ys], 1), np.tile([0.0, 1.0], (12, 1)))
    episode, least, _ = drive(walkers, planner(), start=(-2.0, 0.0), goal=(3.0, 0.0), steps=200)
    assert episode.outcome == "success"
    assert least > TOUCH + 0.08           # before issue 19: 0.05 m to spare


class StopsAt(Walkers):
    """Pedestrian i walks at ``velocity[i]`` until ``t1[i]`` seconds, then stands for ever (as
    CrowdNav's humans stop at their goals)."""

    def __init__(self, start, velocity, t1):
        super().__init__(start, velocity)
        self.t1 = np.asarray(t1, float)

    def at(self, t):
        return self.start + np.clip(t, 0.0, self.t1)[:, None] * self.velocity

    def _place(self, dt):
        self.pos = self.at(self.t)
        self.vel = np.where((self.t < self.t1)[:, None], self.velocity, 0.0)
        self.past.append(self.pos.copy())


def test_a_person_who_stops_in_front_of_the_robot_is_walked_round():
    # walks up from the robot's right and stops across its path, a clearance away from it: every
    # rollout towards the goal breaks the hard clearance and turning away scored worse than
    # standing, so the robot stood there until the time ran out; stalled, it now steers by the way
    # round the standing person
    walkers = StopsAt([[-0.2, -3.0]], [[0.0, 1.0]], [3.0])
    frozen, _, _ = drive(walkers, planner(stall_time=0.0), steps=250)
    assert frozen.outcome == "timeout"
    episode, least, _ = drive(StopsAt([[-0.2, -3.0]], [[0.0, 1.0]], [3.0]), planner(), steps=250)
    assert episode.outcome == "success" and least > TOUCH


def test_clearances_keep_a_way_to_stop_and_widen_with_the_horizon():
    times = np.arange(1, 11) * 0.1
    # one rollout straight ahead at 1 m/s, one standing still; a person standing 1.2 m ahead
    p = np.stack([np.stack([times, 0 * times], 1), np.zeros((10, 2))])
    q = np.tile([[1.2, 0.0]], (1, 10, 1))
    base = np.array([0.6])
    safe, ok, room, full = safety.clearances(p, q, base, times, growth=0.0, stops=(1, 2, 4))
    # driving on touches it at 0.6 m, but stopping after 4 steps (0.4 m) keeps 0.2 m: safe to commit
    assert safe.all() and ok.all()
    assert full[0] == pytest.approx(1.2 - 1.0 - 0.6) and full[1] == pytest.approx(0.6)
    assert room[0] == pytest.approx(1.2 - 0.1 - 0.6)          # the best contingency: stop after one step
    # with no stop contingency the moving rollout is unsafe
    safe, *_ = safety.clearances(p, q, base, times, growth=0.0, stops=())
    assert safe.tolist() == [False, True]
    # a person 0.3 m beyond the farthest reach still counts for the soft cost when within its pad
    far = np.tile([[1.9, 0.0]], (1, 10, 1))
    assert safety.clearances(p, far, base, times, 0.0, pad=0.5)[3][0] == pytest.approx(0.3)
    assert safety.clearances(p, far, base, times, 0.0, pad=0.0)[3][0] == np.inf
    # growth: at 1 m/s of margin growth even standing is too close by the horizon's end (0.6 + 1.0 > 1.2)
    safe, ok, _, full = safety.clearances(p, q, base, times, growth=1.0, stops=(1, 2, 4))
    assert not safe.any() and ok.all() and full[1] == pytest.approx(1.2 - 0.6 - 1.0)


def test_a_person_walking_into_a_standing_robot_makes_standing_unsafe():
    times = np.arange(1, 17) * 0.1
    still = np.zeros((1, 16, 2))
    q = np.array([2.0, 0.0]) + times[:, None] * [-1.4, 0.0]              # walking at it, 1.4 m/s
    safe, ok, _, _ = safety.clearances(still, q[None], np.array([0.6]), times, growth=0.0)
    assert not safe[0] and not ok[0]


def test_track_memory_keeps_walks_on_and_forgets():
    mem = TrackMemory(keep=2.0, fov_deg=180.0, range=6.0, slack=0.25, spread=0.0)
    window = np.array([[[0.5, -1.0], [0.6, -1.0]]])                      # walking +x at 1 m/s (dt 0.1)
    mem.update(0.0, window, [1], [0.0, 0.0], 0.0, 0.1)
    # the robot turns to face +y: the person (now at x 0.6 + t) is on its right, beside / behind its lateral line
    present, vel, age, slots = mem.update(1.0, np.zeros((1, 2, 2)), [0], [0.0, 0.0], np.pi / 2, 0.1)
    assert slots.tolist() == [0] and age[0] == pytest.approx(1.0)
    np.testing.assert_allclose(present[0], [-1.0, -1.6], atol=1e-9)          # robot frame: x ahead (+y), y left (-x)
    np.testing.assert_allclose(vel[0], [0.0, -1.0], atol=1e-9)
    # past keep it is forgotten
    assert len(mem.update(2.5, np.zeros((1, 2, 2)), [0], [0.0, 0.0], np.pi / 2, 0.1)[0]) == 0
    # one that should be in plain sight but is not seen is gone at once (a track that ended)
    mem = TrackMemory(keep=2.0)
    mem.update(0.0, np.array([[[2.9, 0.0], [3.0, 0.0]]]), [1], [0.0, 0.0], 0.0, 0.1)
    assert len(mem.update(0.1, np.zeros((1, 2, 2)), [0], [0.0, 0.0], 0.0, 0.1)[0]) == 0


def test_the_planner_remembers_a_person_who_left_the_field_of_view():
    walkers = Walkers([[1.0, -1.0]], [[0.0, 0.0]])                       # standing ahead-right of the robot
    env = SocialNavEnv("empty", crowd_model=lambda s: walkers, max_steps=50,
                       robot={"start": [0.0, 0.0], "goal": [0.0, 5.0], "jitter": 0.0, "heading": 0.0})
    p = planner(memory=2.0)
    obs, info = env.reset(seed=0)
    p.reset(env)
    seen = []
    for _ in range(25):                                                  # it turns left towards the goal
        action = p.act(obs, info)
        seen.append((bool(obs["pedestrians_visible"][0]), p.last["remembered"]))
        obs, _, term, trunc, info = env.step(action)
        if term or trunc:
            break
    hidden = [n for visible, n in seen if not visible]
    assert seen[0] == (True, 0) and hidden and all(n == 1 for n in hidden[:10])   # out of sight, still accounted for
    forgetful = planner()                                               # the default: no memory
    obs, info = env.reset(seed=0)
    forgetful.reset(env)
    for _ in range(25):
        obs, *_, info = env.step(forgetful.act(obs, info))
        assert forgetful.last["remembered"] == 0


def test_view_factors_set_the_comfort_multiplier_only():
    from tests.test_navigation_intent_planner import FakeIntentModel, gaits_for, straight_observation

    class FromBehind(FakeIntentModel):
        def predict(self, gaits):
            out = super().predict(gaits)
            out.view_group_probs = np.tile(np.eye(4)[2], (len(gaits), 1))
            return out
    obs = straight_observation()
    obs["gaits"] = np.zeros((3, 5, 16, 3), np.float32)
    obs["gaits"][[0, 2]] = gaits_for(obs["pedestrians"][[0, 2]])
    paper, safe = IntentPredictor(FromBehind()), IntentPredictor(FromBehind(), view_factors=[1, 1, 1, 1])
    assert (paper.predict(obs).C == 0).all()
    assert safe.predict(obs).C == pytest.approx(np.full(2, 1.1271))
    with pytest.raises(ValueError, match="view_factors"):
        IntentPredictor(FromBehind(), view_factors=[1, 1])


def test_collisions_are_told_apart_by_fault():
    dt = 0.1
    person = np.array([[[1.0, 0.0]], [[0.5, 0.0]]])
    # the robot standing, the person walking into it: the person's fault
    ep = Episode(np.array([[0.0, 0.0], [0.0, 0.0]]), person, np.ones(1), np.array([5.0, 0.0]), "collision_person", dt)
    f = collision_fault(ep, 0.3, 0.25)
    assert f["fault"] == "person" and f["person_closing"] == pytest.approx(5.0)
    # the robot driving at a standing person: the robot's
    still = np.array([[[0.6, 0.0]], [[0.6, 0.0]]])
    ep = Episode(np.array([[0.0, 0.0], [0.1, 0.0]]), still, np.ones(1), np.array([5.0, 0.0]), "collision_person", dt)
    assert collision_fault(ep, 0.3, 0.25)["fault"] == "robot"
    # driving away while hit from behind: the person's
    ep = Episode(np.array([[0.1, 0.0], [0.2, 0.0]]), np.array([[[-0.6, 0.0]], [[-0.2, 0.0]]]), np.ones(1),
                 np.array([5.0, 0.0]), "collision_person", dt)
    assert collision_fault(ep, 0.3, 0.25)["fault"] == "person"
    assert collision_fault(Episode(np.zeros((2, 2)), person, np.ones(1), np.ones(2), "success", dt), 0.3, 0.25) is None
    with pytest.raises(ValueError, match="no person is within"):
        collision_fault(Episode(np.zeros((2, 2)), person + 3, np.ones(1), np.ones(2), "collision_person", dt), 0.3, 0.25)


def test_the_shipped_methods_set_their_view_factors():
    from ewarenet.navigation import methods
    from tests.test_navigation_intent_planner import FakeIntentModel
    built = {name: methods.build(methods.load_method(name), FakeIntentModel()) for name in ("intent", "intent_paper_vg")}
    assert built["intent"].predictor.view_factors.tolist() == [1, 1, 1, 1]                  # the deviation
    assert built["intent_paper_vg"].predictor.view_factors.tolist() == [1, 0.5, 0, 0.5]     # the paper's
    assert all(p.safety for p in built.values())


def test_the_goal_field_goes_round_blocked_discs():
    from ewarenet.navigation.goal_field import GoalField
    open_field = GoalField((0.0, 4.0), [], (-5, -5, 5, 5), 0.35)
    disc = GoalField((0.0, 4.0), [], (-5, -5, 5, 5), 0.35, discs=(np.array([[0.0, 2.0]]), np.array([0.65])))
    start = np.array([[0.0, 0.0]])
    assert abs(open_field.value(start)[0] - 4.0) < 0.1
    assert disc.value(start)[0] > open_field.value(start)[0] + 0.1        # the way round the disc is longer
    beside = np.array([[1.0, 2.0]])                                       # off the disc: about the straight way
    assert abs(disc.value(beside)[0] - open_field.value(beside)[0]) < 0.15
