"""The navigation package depends on the exported artifacts only: importing it (in a fresh
interpreter) pulls in neither torch nor the training package, and no module of it so much as
names one in an import statement (a lazy import inside a function would escape the first check).
The learned policy's subpackage ``ewarenet.navigation.policy`` alone may import torch and
stable-baselines3 (PPO); it too stays clear of the training package."""
import ast
import sys
from pathlib import Path

from tests.test_contract import FORBIDDEN, clean_run, imported

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "ewarenet" / "navigation"
NAV_FORBIDDEN = (*FORBIDDEN, "ewarenet.synthetic")
# what a navigation module may import: the standard library, numpy, gymnasium, PyYAML (the
# scenario and planner files), ompl (RRT / PRM), matplotlib and imageio (the benchmark's pictures),
# Hydra and OmegaConf (the benchmark's entry point only), the consumer contract and itself;
# torch / onnxruntime only inside the contract's loader
ALLOWED = ("numpy", "gymnasium", "yaml", "ompl", "matplotlib", "imageio", "hydra", "omegaconf",
           "ewarenet.contract", "ewarenet.navigation")
POLICY = PACKAGE / "policy"
POLICY_ALLOWED = (*ALLOWED, "torch", "stable_baselines3")
# the training package stays out of the policy subpackage as out of the rest
TRAINING = tuple(n for n in NAV_FORBIDDEN if n.startswith("ewarenet."))

# every module but the policy subpackage (walk_packages would import it to walk into it)
USE_NAVIGATION = r"""
import json, pkgutil, importlib, sys
import ewarenet.navigation as nav
names = [m.name for m in pkgutil.iter_modules(nav.__path__, "ewarenet.navigation.")
         if m.name != "ewarenet.navigation.policy"]
for n in names:
    importlib.import_module(n)
print(json.dumps({"modules": sorted(sys.modules), "names": names}))
"""
USE_POLICY = r"""
import json, pkgutil, importlib, sys
import ewarenet.navigation.policy as pol
for m in pkgutil.walk_packages(pol.__path__, "ewarenet.navigation.policy."):
    importlib.import_module(m.name)
print(json.dumps({"modules": sorted(sys.modules)}))
"""


def test_importing_navigation_pulls_in_no_torch_and_no_training_code(tmp_path):
    out = clean_run(USE_NAVIGATION, cwd=tmp_path)
    assert imported(out["modules"], NAV_FORBIDDEN) == []
    ours = {k for k in out["modules"] if k.split(".")[0] == "ewarenet"}
    assert {k for k in ours if not k.startswith(("ewarenet.contract", "ewarenet.navigation"))} == {"ewarenet"}
    assert "ewarenet.navigation.comfort" in ours
    assert "ewarenet.navigation.train_policy" in out["names"]      # the entry point imports no torch either


def test_the_policy_subpackage_imports_torch_but_no_training_code(tmp_path):
    out = clean_run(USE_POLICY, cwd=tmp_path)
    assert imported(out["modules"], TRAINING) == []
    assert "ewarenet.navigation.policy.export" in out["modules"]


def imports_of(path: Path) -> list[tuple[int, str]]:
    names = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            names.append((node.lineno, node.module))
    return names


def disallowed(names: list[tuple[int, str]], allowed=ALLOWED) -> list[tuple[int, str]]:
    ok = lambda n: (n.split(".")[0] in sys.stdlib_module_names or n == "ewarenet"
                    or any(n == a or n.startswith(a + ".") for a in allowed))
    return [(line, n) for line, n in names if not ok(n)]


def test_no_navigation_module_names_a_forbidden_import():
    files = sorted(PACKAGE.rglob("*.py"))
    assert PACKAGE / "comfort.py" in files and POLICY / "export.py" in files
    allowed = lambda f: POLICY_ALLOWED if POLICY in f.parents else ALLOWED
    bad = {f"{f.relative_to(ROOT)}:{line}": n for f in files for line, n in disallowed(imports_of(f), allowed(f))}
    assert bad == {}
    assert disallowed([(1, "torch"), (2, "stable_baselines3.ppo"), (3, "ewarenet.models")], POLICY_ALLOWED) == \
        [(3, "ewarenet.models")]
    assert disallowed([(1, "torch"), (2, "ewarenet.models.ecn"), (3, "numpy.linalg"), (4, "os")]) == \
        [(1, "torch"), (2, "ewarenet.models.ecn")]
