"""The layout a recording opens with: the scene, the controllers' signals, the policy graph,
the logs and the learning curve, readable without a click.

Rerun's view queries take no wildcard inside a path, so the phi and predicate views list each
controller by key: every key the checked program's actions can bind (a superset of the ones a
run uses; a listed path with no data shows nothing).
"""

from __future__ import annotations

from typing import Iterable, Sequence

import rerun.blueprint as rrb

from cbl.lang.checked import CheckedProgram, ControllerAction
from cbl.record import paths as P


def possible_keys(checked: CheckedProgram) -> list[str]:
    """Controller keys of every binding the programs' actions allow, in declaration order."""
    keys: dict[str, None] = {}
    for program in checked.programs.values():
        for action in program.actions:
            if not isinstance(action, ControllerAction):
                continue
            for p in action.primitives:
                for s in p.sensor.candidates:
                    for e in p.effector.candidates:
                        keys[P.controller_key(p.potential, s, e)] = None
    return list(keys)


def _series_view(keys: Sequence[str], series: str, name: str) -> rrb.TimeSeriesView:
    contents = P.includes(P.controller(k, series) for k in keys) or [f"+ {P.CONTROLLERS}/**"]
    return rrb.TimeSeriesView(origin=P.CONTROLLERS, contents=contents, name=name)


Eye = tuple[tuple[float, float, float], tuple[float, float, float]]  # camera position, target


def _graphs(programs: Sequence[str]) -> rrb.View | rrb.Container:
    if not programs:
        return rrb.GraphView(origin=P.POLICY, name="policy")
    views = [rrb.GraphView(origin=P.path(P.POLICY, p), name=f"policy {p}") for p in programs]
    return views[0] if len(views) == 1 else rrb.Tabs(*views)


def make_blueprint(keys: Iterable[str], programs: Sequence[str] = (), cameras: Sequence[str] = (),
                   eye: Eye | None = None) -> rrb.Blueprint:
    """``keys``: controller keys to plot; ``programs``: one policy-graph tab each (the run's
    program first); ``eye``: where the 3-D view looks from, and at."""
    keys = list(keys)
    controls = rrb.archetypes.EyeControls3D(position=eye[0], look_target=eye[1]) if eye else None
    scene: rrb.View | rrb.Container = rrb.Spatial3DView(origin=P.WORLD, name="scene",
                                                        eye_controls=controls)
    if cameras:
        views = [rrb.Spatial2DView(origin=P.path(P.CAMERAS, c), name=c) for c in cameras]
        scene = rrb.Vertical(scene, rrb.Horizontal(*views), row_shares=[3, 1])
    signals = rrb.Horizontal(
        rrb.Tabs(_series_view(keys, "phi", "phi"), _series_view(keys, "dphi", "dphi/dt")),
        _series_view(keys, "predicate", "predicates (X=-2, -=-1, 0, 1)"),
    )
    left = rrb.Vertical(scene, signals, row_shares=[3, 2])
    right = rrb.Vertical(
        _graphs(programs),
        rrb.Tabs(
            rrb.TextLogView(origin="/", contents=[f"+ {P.LOG}/**", f"+ {P.CONTROLLERS}/**"],
                            name="log"),
            rrb.TimeSeriesView(origin=P.LEARNING, name="learning",
                               contents=[f"+ {P.LEARNING}/**", f"- {P.LEARNING}/q/**"]),
            rrb.TimeSeriesView(origin=f"{P.LEARNING}/q", name="Q-values"),
            rrb.TextDocumentView(origin=P.PROCEDURAL, name="procedural policy"),
            rrb.TextDocumentView(origin=P.PROGRAM, name="program"),
        ),
        row_shares=[1, 1],
    )
    return rrb.Blueprint(
        rrb.Horizontal(left, right, column_shares=[3, 2]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        # collapsed: the play controls and time stay, the streams tree would take a quarter of
        # the window
        rrb.TimePanel(state="collapsed", timeline=P.SIM_TIME, **_following()),
    )


def _following() -> dict[str, str]:
    """Follow the latest data: ``play_state="following"`` where the installed rerun-sdk has it
    (0.41-0.45; 0.46 dropped the argument and follows a live stream by default)."""
    import inspect

    params = inspect.signature(rrb.TimePanel.__init__).parameters
    return {"play_state": "following"} if "play_state" in params else {}
