"""The pure core (lang, control, runtime, learn) imports and runs with mujoco and rerun unimportable."""

import subprocess
import sys
from pathlib import Path

CODE = r"""
import sys
sys.modules['mujoco'] = None
sys.modules['rerun'] = None
import pkgutil, importlib, cbl
for pkg in ('cbl.lang', 'cbl.control', 'cbl.runtime', 'cbl.learn', 'cbl.testing'):
    mod = importlib.import_module(pkg)
    for info in pkgutil.iter_modules(mod.__path__):
        importlib.import_module(f'{pkg}.{info.name}')
from cbl.lang.load import load_program
from cbl.runtime.interpreter import Interpreter
from cbl.testing.planar import PlanarPlant
c = load_program(sys.argv[1])
ep = Interpreter(c, PlanarPlant(c.robot)).run_episode('reach_touch', scene='front', seed=1)
assert ep.goal, ep
print('pure ok')
"""


def test_core_runs_without_mujoco_and_rerun():
    prog = Path(__file__).parent / "programs" / "planar.cbl"
    out = subprocess.run([sys.executable, "-c", CODE, str(prog)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "pure ok" in out.stdout


LAYERS = r"""
import sys
sys.modules['cbl.learn'] = None  # the runtime runs hand-written programs without learning
from cbl.lang.load import load_program
from cbl.runtime.interpreter import Interpreter
from cbl.testing.planar import PlanarPlant
c = load_program(sys.argv[1])
ep = Interpreter(c, PlanarPlant(c.robot)).run_episode('reach_touch', scene='front', seed=1)
assert ep.goal and ep.reward == 1.0, ep
print('layers ok')
"""


def test_the_runtime_does_not_depend_on_learning():
    prog = Path(__file__).parent / "programs" / "planar.cbl"
    out = subprocess.run([sys.executable, "-c", LAYERS, str(prog)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "layers ok" in out.stdout
