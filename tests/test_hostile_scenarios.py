"""Scenario files from elsewhere: a name is never a path, and describing a bad value never expands it
(a YAML alias bomb in a field costs nothing to refuse)."""
import tracemalloc

import pytest

from ewarenet.contract.text import brief
from ewarenet.navigation.scenario import load_scenario

pytest.importorskip("yaml")


def test_a_scenario_name_that_is_a_path_is_refused(tmp_path):
    for name in ("../../../escaped_picture", "/tmp/x", "a/b", ".hidden", "", "x" * 65):
        (tmp_path / "s.yaml").write_text(f"name: {name!r}\n")
        with pytest.raises(ValueError, match="s.yaml: name must be 1-64 letters, digits"):
            load_scenario(tmp_path / "s.yaml")
    (tmp_path / "s.yaml").write_text("name: my_scene-2.v1\n")
    assert load_scenario(tmp_path / "s.yaml").name == "my_scene-2.v1"


def alias_bomb(levels: int) -> str:
    """A scenario whose ``name`` is a list that expands to 9 ** levels strings (a few hundred bytes)."""
    items = ["&a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    items += [f"&a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, levels + 1)]
    return "name: [" + ", ".join(items) + "]\n"


def test_an_alias_bomb_is_refused_without_expanding_it(tmp_path):
    (tmp_path / "bomb.yaml").write_text(alias_bomb(6))      # 9^6 = 531,441 strings once expanded
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=r"bomb.yaml: name must be a string, got \[\['lol'") as err:
            load_scenario(tmp_path / "bomb.yaml")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(str(err.value)) < 200
    assert peak < 20e6, f"describing the bad value took {peak / 1e6:.0f} MB"     # its full repr: ~3 GB


def test_brief_is_bounded_and_says_where_it_cut():
    assert brief("abc") == "'abc'"
    assert len(brief(list(range(10 ** 6)), 40)) <= 40
    nested = []
    for _ in range(50):
        nested = [nested, nested]
    assert brief(nested).endswith("]") or brief(nested).endswith("...")
    assert len(brief("x" * 10 ** 6, 60)) == 60 and brief("x" * 10 ** 6, 60).endswith("...")


@pytest.mark.parametrize("text,message", [
    ("robot: {heading: .nan}", "robot.heading must be a finite number, got nan"),
    ("obstacle_jitter: .nan", "obstacle_jitter must be a finite number"),
    ("reaction: {rate: .nan}", "reaction.rate must be a finite number"),
    ("reward: {goal_weight: .inf}", "reward.goal_weight must be a finite number"),
    ("dt: .inf", "dt must be a finite number"),
    ("max_steps: 1.0e9", r"max_steps must be a number, got the text '1.0e9' \(YAML reads an exponent"),
    ("max_steps: 1000000000", "max_steps 1000000000 is more than 36000"),
    ("arena: [0, 0, 0, 0]", r"arena must be \[x0, y0, x1, y1\] with x0 < x1 and y0 < y1"),
    ("robot: {radius: 1.0e+9}", "robot.radius 1000000000.0 does not fit in the arena"),
    ("robot: {start: [9.5, 0], goal: [0, 0], jitter: 1.0}", r"robot.start \[9.5, 0.0\] lies outside the arena .* "
                                                             "once jittered by up to robot.jitter = 1.0 m"),
    ("dt: 0.1\ndt: 0.2", "not valid YAML .*key 'dt' appears twice"),
])
def test_a_scenario_that_would_pass_as_success_or_hang_is_refused(tmp_path, text, message):
    (tmp_path / "bad.yaml").write_text("name: bad\narena: [-10, -10, 10, 10]\n" + text + "\n"
                                       if not text.startswith("arena") else "name: bad\n" + text + "\n")
    with pytest.raises(ValueError, match="bad.yaml.*" + message):
        load_scenario(tmp_path / "bad.yaml")


def test_a_scenario_file_that_is_not_utf8_names_the_file(tmp_path):
    (tmp_path / "latin.yaml").write_bytes("name: caf\xe9\n".encode("latin-1"))
    with pytest.raises(ValueError, match="latin.yaml: not valid YAML"):
        load_scenario(tmp_path / "latin.yaml")


def _bench_cfg(**over):
    return {"scenarios": ["empty"], "methods": ["go_to_goal"], "episodes": 1, "seed": 0, "workers": 1, "threads": 1,
            "pictures": False, "outputs": "outputs", "body_fps": 30.0, "window": None, **over}


def test_two_scenarios_of_one_name_are_refused_not_merged(tmp_path):
    pytest.importorskip("gymnasium")
    from ewarenet.navigation.benchmark import run
    from ewarenet.navigation.scenario import scenario_path

    copy = tmp_path / "copy.yaml"
    copy.write_text(scenario_path("crossing").read_text())          # another file, named crossing too
    with pytest.raises(ValueError, match=r"scenarios: .*copy.yaml and crossing are both named 'crossing'"):
        run(_bench_cfg(scenarios=["crossing", str(copy)]), tmp_path / "run")
    assert not (tmp_path / "run" / "episodes.csv").exists()


@pytest.mark.parametrize("over,message", [({"episodes": 0}, "episodes must be a positive integer"),
                                          ({"workers": 0}, "workers must be a positive integer"),
                                          ({"scenarios": []}, "scenarios must name at least one"),
                                          ({"methods": ["go_to_goal", "go_to_goal"]}, r"methods names \['go_to_goal'\]")])
def test_benchmark_keys_that_would_score_nothing_are_refused(tmp_path, over, message):
    pytest.importorskip("gymnasium")
    from ewarenet.navigation.benchmark import run

    with pytest.raises(ValueError, match="benchmark: " + message):
        run(_bench_cfg(**over), tmp_path / "run")


def crowd_csv(path, rows, header="frame,ped,x,y"):
    path.write_text(header + "\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return path


def test_a_crowd_file_from_elsewhere_names_what_is_wrong(tmp_path):
    from ewarenet.navigation.replay import load_tracks, read_crowd

    (tmp_path / "latin.csv").write_bytes("frame,ped,x,y\n0,1,0.5,1\n10,1,0.9,1 \xe9\n".encode("latin-1"))
    with pytest.raises(ValueError, match="latin.csv: not UTF-8 text"):
        read_crowd(tmp_path / "latin.csv")
    crowd_csv(tmp_path / "far.csv", [(0, 1, 0.0, 0.0), (10, 1, 1e300, 0.0)])
    with pytest.raises(ValueError, match=r"far.csv:3: coordinate beyond 100000 m"):
        read_crowd(tmp_path / "far.csv")
    crowd_csv(tmp_path / "fast.csv", [(0, 1, 0.0, 0.0), (10, 1, 50.0, 0.0), (0, 2, 0.0, 1.0), (10, 2, 0.5, 1.0)])
    with pytest.raises(ValueError, match=r"fast.csv: pedestrian 1 moves 125 m/s between frames 0 and 10"):
        load_tracks(tmp_path / "fast.csv")


def test_a_replay_with_nobody_in_its_span_is_refused_not_scored(tmp_path):
    pytest.importorskip("gymnasium")
    from ewarenet.navigation.world import SocialNavEnv

    crowd_csv(tmp_path / "few.csv", [(f, 1, 0.1 * f / 10, 2.0) for f in range(0, 200, 10)])
    for start in (0.0, 1000.0):
        (tmp_path / "s.yaml").write_text(f"name: s\ncrowd:\n  replay: {{file: {tmp_path / 'few.csv'}, "
                                         f"start_time: {start}}}\n")
        if start == 0.0:
            SocialNavEnv(str(tmp_path / "s.yaml"))              # someone walks in this span
            continue
        with pytest.raises(ValueError, match=r"s: crowd.replay of .*few.csv holds no pedestrian from t = 999"):
            SocialNavEnv(str(tmp_path / "s.yaml"))
