"""What recording costs: time per tick with and without the Rerun recorder.

Three streams, each timed bare and recorded (median of ``--repeats`` runs; the recorded time
includes every flush and the final close, i.e. the whole cost of the .rrd). Times are the
process's CPU time (``time.process_time``: all threads, so rerun's encoder and writer threads
count), which other work on a shared machine disturbs far less than wall time:

1. synthetic: the interpreter's per-tick hook calls with two primitives, no plant;
2. mujoco: Dexter's model (robots/dexter/dexter.xml; the test's tiny model if absent) stepped
   5 substeps per tick, the recorder drawing geoms, poses, contacts and fingertip forces;
3. planar: real interpreter episodes of reach_touch on the planar test plant.

    python benchmarks/record.py [--ticks N] [--repeats R]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable


REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cbl.lang.checked import (  # noqa: E402
    CheckedProgram, ControllerAction, PotentialDef, PrimitiveDef, ProgramDef, Slot, StateItem)
from cbl.record import Recorder  # noqa: E402
from cbl.runtime.observer import Observer, PrimitiveSample, TickView  # noqa: E402
import _args  # benchmarks/_args.py: the shared argument types

KEYS = ("reach(x_sat, arm_left)", "touch(f_hand_left, hand_left)")


def _checked() -> CheckedProgram:
    prims = tuple(PrimitiveDef(k.split("(")[0], Slot(s, "resource", "x", (s,)), Slot(e, "resource", "theta", (e,)))
                  for k, (s, e) in zip(KEYS, (("x_sat", "arm_left"), ("f_hand_left", "hand_left"))))
    prog = ProgramDef("go", (ControllerAction(prims),), (StateItem("potential", "reach"),))
    pots = {p.potential: PotentialDef(p.potential, "x", "theta", "quadratic") for p in prims}
    return CheckedProgram("bench.cbl", None, pots, {"go": prog}, {})


def _views(n: int) -> list[TickView]:
    out = []
    for k in range(1, n + 1):
        phi = math.exp(-k / 200)
        out.append(TickView(k, k * 0.01, "go", ("0",), "touch <| reach", tuple(
            PrimitiveSample(key, key.split("(")[0], phi, -phi / 200, "0") for key in KEYS)))
    return out


def _median(f: Callable[[], float], repeats: int) -> float:
    return statistics.median(f() for _ in range(repeats))


def synthetic(ticks: int, repeats: int, out: Path) -> tuple[float, float]:
    views = _views(ticks)
    checked = _checked()

    def run(recorded: bool) -> float:
        obs: Observer = Recorder(out / "syn.rrd", checked=checked, program="go") if recorded else Observer()
        t0 = time.process_time()
        obs.on_episode_start(0, None, 0)
        for v in views:
            obs.on_tick(v)
        if recorded:
            obs.close()  # type: ignore[attr-defined]
        return (time.process_time() - t0) / ticks

    return _median(lambda: run(False), repeats), _median(lambda: run(True), repeats)


class _MjPlant:
    def __init__(self, xml: Path | None):
        import mujoco

        self.mujoco = mujoco
        if xml is not None:
            self.model = mujoco.MjModel.from_xml_path(str(xml))
        else:
            from tests.test_record_mujoco import XML

            self.model = mujoco.MjModel.from_xml_string(XML)
        self.data = mujoco.MjData(self.model)
        self.control_dt = 5 * self.model.opt.timestep

    @property
    def time(self) -> float:
        return float(self.data.time)

    def step(self) -> None:
        self.mujoco.mj_step(self.model, self.data, 5)
        self.mujoco.mj_kinematics(self.model, self.data)


def mujoco_stream(ticks: int, repeats: int, out: Path, every: int) -> tuple[float, float, str]:
    xml = REPO / "robots" / "dexter" / "dexter.xml"
    views = _views(ticks)
    checked = _checked()

    def run(recorded: bool) -> float:
        plant = _MjPlant(xml if xml.exists() else None)
        obs: Observer = (Recorder(out / "mj.rrd", checked=checked, program="go", plant=plant,
                                  every=every) if recorded else Observer())
        t0 = time.process_time()
        obs.on_episode_start(0, None, 0)
        for v in views:
            plant.step()
            if v.tick % every == 0:  # as the interpreter calls tick observers
                obs.on_tick(v)
        if recorded:
            obs.close()  # type: ignore[attr-defined]
        return (time.process_time() - t0) / ticks

    name = "dexter.xml" if xml.exists() else "tiny test model"
    return _median(lambda: run(False), repeats), _median(lambda: run(True), repeats), name


def planar(episodes: int, repeats: int, out: Path, every: int) -> tuple[float, float, int]:
    from cbl.lang.load import load_program
    from cbl.runtime.interpreter import Interpreter
    from cbl.testing.planar import PlanarPlant

    checked = load_program(REPO / "tests" / "programs" / "planar.cbl")
    ticks = 0

    def run(recorded: bool) -> float:
        nonlocal ticks
        plant = PlanarPlant(checked.robot)
        obs = ([Recorder(out / "planar.rrd", checked=checked, program="reach_touch", plant=plant,
                         every=every)] if recorded else [])
        interp = Interpreter(checked, plant, observers=obs)
        t0 = time.process_time()
        ticks = sum(interp.run_episode("reach_touch", episode=e, scene=("front", "hidden")[e % 2],
                                       seed=e).result.ticks for e in range(episodes))
        for o in obs:
            o.close()
        return (time.process_time() - t0) / ticks

    return _median(lambda: run(False), repeats), _median(lambda: run(True), repeats), ticks


def _line(name: str, bare: float, rec: float, note: str = "") -> None:
    print(f"{name:<34} bare {bare * 1e6:8.1f} us/tick   recorded {rec * 1e6:8.1f} us/tick   "
          f"recorder {(rec - bare) * 1e6:7.1f} us/tick   ratio {rec / bare:5.2f}  {note}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=_args.positive, default=3000)
    ap.add_argument("--repeats", type=_args.positive, default=3)
    ap.add_argument("--episodes", type=_args.positive, default=6)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        bare, rec = synthetic(a.ticks, a.repeats, out)
        _line("synthetic hooks, 2 primitives", bare, rec, f"({(out / 'syn.rrd').stat().st_size / a.ticks:.0f} B/tick)")
        for every in (1, 5):
            bare, rec, name = mujoco_stream(a.ticks, a.repeats, out, every)
            _line(f"mujoco {name}, every={every}", bare, rec,
                  f"({(out / 'mj.rrd').stat().st_size / a.ticks:.0f} B/tick)")
        for every in (1, 10):
            bare, rec, ticks = planar(a.episodes, a.repeats, out, every)
            _line(f"planar interpreter, every={every}", bare, rec, f"({ticks} ticks)")


if __name__ == "__main__":
    main()
