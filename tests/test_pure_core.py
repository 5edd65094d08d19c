"""The pure core (lang, control, runtime, learn) imports and runs with mujoco and rerun
unimportable, and the runtime runs without learning."""

import subprocess
import sys
from pathlib import Path

EPISODE = r"""
from cbl.lang.load import load_program
from cbl.runtime.interpreter import Interpreter
from cbl.testing.planar import PlanarPlant
c = load_program(sys.argv[1])
ep = Interpreter(c, PlanarPlant(c.robot)).run_episode('reach_touch', scene='front', seed=1)
assert ep.goal and ep.reward == 1.0, ep
print('episode ok')
"""

PURE = r"""
import sys
sys.modules['mujoco'] = None
sys.modules['rerun'] = None
import pkgutil, importlib, cbl
for pkg in ('cbl.lang', 'cbl.control', 'cbl.runtime', 'cbl.learn', 'cbl.testing'):
    mod = importlib.import_module(pkg)
    for info in pkgutil.iter_modules(mod.__path__):
        importlib.import_module(f'{pkg}.{info.name}')
""" + EPISODE

LAYERS = r"""
import sys
sys.modules['cbl.learn'] = None  # the runtime runs hand-written programs without learning
""" + EPISODE


def run_episode_script(code: str) -> None:
    prog = Path(__file__).parent / "programs" / "planar.cbl"
    out = subprocess.run([sys.executable, "-c", code, str(prog)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "episode ok" in out.stdout


def test_core_runs_without_mujoco_and_rerun():
    run_episode_script(PURE)


def test_the_runtime_does_not_depend_on_learning():
    run_episode_script(LAYERS)
