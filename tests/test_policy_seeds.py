"""scripts/policy_seeds.py: learned rows grouped by budget over seeds, pooled Wilson intervals."""
import csv
import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("policy_seeds", ROOT / "scripts" / "policy_seeds.py")
policy_seeds = importlib.util.module_from_spec(spec)
spec.loader.exec_module(policy_seeds)

COLUMNS = ["scenario", "method", "seed", "success", "collision_person", "collision_robot_fault", "note"]


def run(tmp_path, name, rows):
    d = tmp_path / name
    d.mkdir()
    with (d / "episodes.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        w.writerows(dict(zip(COLUMNS, r)) for r in rows)
    return d


def note(seed, steps="100,352"):
    return f"PPO (CrowdMove), {steps} training steps, 9.6 min, seed {seed}"


def test_seeds_pool_and_other_methods_once(tmp_path):
    a = run(tmp_path, "a", [("hotel", "ppo_crowdmove", e, int(e < 3), int(e >= 3), int(e == 9), note(0)) for e in range(10)]
            + [("hotel", "intent", e, 1, 0, 0, "") for e in range(10)])
    b = run(tmp_path, "b", [("hotel", "ppo_crowdmove", e, int(e < 7), int(e >= 7), 0, note(1)) for e in range(10)]
            + [("hotel", "ppo_crowdmove", e, 1, 0, 0, note(0, "1,000,448")) for e in range(10)])
    lines = policy_seeds.table([a, b]).splitlines()
    quick = [ln for ln in lines if "| ppo_crowdmove | 100,352 |" in ln]
    assert len(quick) == 1
    cells = [c.strip() for c in quick[0].split("|")[1:-1]]
    assert cells[3:6] == ["0, 1", "30 / 70", "50 ± 20"]
    assert cells[6].startswith("50 [") and cells[7] == "70 / 30" and cells[9] == "5"   # 1 robot-fault of 20
    assert any("| ppo_crowdmove | 1,000,448 | 0 | 100 |" in ln for ln in lines)
    assert any("| intent | - | - | 100 |" in ln for ln in lines)


def test_a_learned_row_without_its_budget_is_an_error(tmp_path):
    a = run(tmp_path, "a", [("hotel", "ppo_ewarenet", 0, 1, 0, 0, "PPO (EWareNet)")])
    with pytest.raises(ValueError, match="without its training budget"):
        policy_seeds.table([a])
    with pytest.raises(FileNotFoundError, match="no episodes.csv"):
        policy_seeds.table([tmp_path])
