"""One learning trial: a program learned over an experiment's stages, saved after every episode.

A trial is independent and reproducible: every episode's random streams (scene choice, plant,
exploration, sampled references, tie-breaks) are seeded from (seed, trial, episode), so a run
resumed from its last saved episode continues exactly as an uninterrupted one would. After the
last episode the greedy policy (no exploration, no learning) runs once per scene of the last
stage; those runs measure the optimum that normalises the learning curve and the transitions
that draw the policy graph.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from cbl.errors import CblDataError
from cbl.lang.checked import CheckedProgram, StageDef
from cbl.learn.declarative import QPolicy
from cbl.learn.learner import Learner, interpreter_for, learner_from_policy, new_learner
from cbl.learn.plan import Plan, params_text
from cbl.learn.trial_file import (EpisodeRecord, check_resume, restore_binder, save_trial,
                                  trial_doc)
from cbl.runtime.interpreter import Interpreter
from cbl.runtime.observer import Observer
from cbl.runtime.params import RunParams
from cbl.runtime.plant import Plant
from cbl.runtime.results import EpisodeResult


def episode_seed(plan: Plan, episode: int, stream: int = 0) -> np.random.Generator:
    return np.random.default_rng([plan.seed, plan.trial, episode, stream])


def choose_scene(plan: Plan, stage: StageDef, episode: int, scenes_all: tuple[str, ...]) -> str:
    scenes = stage.scenes or scenes_all
    if not scenes:
        raise CblDataError("the robot describes no scenes ([scenes.NAME] in its robot.toml): "
                           "an episode draws its object from one")
    return scenes[int(episode_seed(plan, episode, 0).integers(len(scenes)))]


def reseed(interp: Interpreter, learner: Learner, plan: Plan, episode: int) -> None:
    """Every random stream of this episode from (seed, trial, episode)."""
    interp.rng.bit_generator.state = episode_seed(plan, episode, 2).bit_generator.state
    if learner.table is not None:
        learner.table.rng.bit_generator.state = episode_seed(plan, episode, 3).bit_generator.state
    if learner.procedural is not None:
        learner.procedural.rng.bit_generator.state = episode_seed(plan, episode, 4).bit_generator.state
    for i, name in enumerate(sorted(learner.subtables)):
        learner.subtables[name].rng.bit_generator.state = \
            episode_seed(plan, episode, 5 + i).bit_generator.state


def run_trial(
    checked: CheckedProgram,
    plan: Plan,
    plant: Plant,
    *,
    checkpoint: Path | None = None,
    resume: bool = False,
    params: RunParams | None = None,
    observers: tuple[Observer, ...] = (),
    on_episode: Callable[[EpisodeRecord], None] | None = None,
    learner: Learner | None = None,
    explore: bool = True,
    learning: bool = True,
    greedy_runs: bool = True,
) -> dict[str, Any]:
    """Run (or resume) one trial; returns the trial document that is also saved to
    ``checkpoint`` after every episode. ``learner`` (a fresh one by default) is updated in
    place, also when resuming; ``explore``/``learning`` off run its policy greedily as it is."""
    rng = np.random.default_rng([plan.seed, plan.trial])
    if learner is None:
        learner = new_learner(checked, plan.program, rng)
    records: list[EpisodeRecord] = []
    plan = replace(plan, params=params_text(params or RunParams()))
    if resume and checkpoint is not None and checkpoint.exists():
        doc = check_resume(checkpoint, plan, params)
        records = [EpisodeRecord(**r) for r in doc["records"]]
        saved = learner_from_policy(checked, doc["policy"], rng)
        learner.table, learner.procedural, learner.memory = saved.table, saved.procedural, saved.memory
        learner.subtables = saved.subtables
        if doc.get("done"):
            return doc
    interp = interpreter_for(checked, plant, learner, params=params, observers=observers,
                             explore=explore, learning=learning)
    if resume and records:  # (saved: checked by load_trial)
        restore_binder(interp.binder, doc.get("binder"))
    scenes_all = tuple(checked.robot.scenes) if checked.robot else ()
    qpolicies = [p for p in interp.policies.values() if isinstance(p, QPolicy)]
    for episode in range(len(records), plan.episodes):
        stage_index, stage = plan.stage_of(episode)
        if plan.explore_after is not None:
            for qpolicy in qpolicies:  # (the top program's and those it runs as actions)
                qpolicy.explore = episode < plan.explore_after
        scene = choose_scene(plan, stage, episode, scenes_all)
        seed = int(episode_seed(plan, episode, 1).integers(2**31 - 1))
        reseed(interp, learner, plan, episode)
        ep = interp.run_episode(plan.program, episode=episode, scene=scene, seed=seed,
                                only=stage.only or None)
        if learner.procedural is not None and learning:
            learner.procedural.fit()
        rec = record_of(ep, stage_index)
        records.append(rec)
        if checkpoint is not None:
            save_trial(checkpoint, trial_doc(plan, learner, records, done=False,
                                             binder=interp.binder))
        if on_episode is not None:
            on_episode(rec)
    greedy = greedy_runs_of(checked, plan, plant, learner, params=params) if greedy_runs else []
    doc = trial_doc(plan, learner, records, done=True, greedy=greedy, binder=interp.binder)
    if checkpoint is not None:
        save_trial(checkpoint, doc)
    return doc


def record_of(ep: EpisodeResult, stage: int) -> EpisodeRecord:
    top = ep.top_transitions
    return EpisodeRecord(ep.episode, stage, ep.scene or "", ep.seed, ep.goal, float(ep.reward),
                         len(top), ep.result.ticks, float(top[-1].time) if top else 0.0, ep.message,
                         len(ep.restores))


def greedy_runs_of(checked: CheckedProgram, plan: Plan, plant: Plant, learner: Learner, *,
                params: RunParams | None = None) -> list[dict[str, Any]]:
    """The learned policy without exploration or learning, once per scene of the last stage."""
    if not plan.stages:
        return []
    interp = interpreter_for(checked, plant, learner, params=params, explore=False, learning=False)
    scenes = plan.stages[-1].scenes or (tuple(checked.robot.scenes) if checked.robot else ())
    out = []
    for k, scene in enumerate(scenes):
        episode = plan.episodes + k
        reseed(interp, learner, plan, episode)
        ep = interp.run_episode(plan.program, episode=episode, scene=scene,
                                seed=int(episode_seed(plan, episode, 1).integers(2**31 - 1)),
                                only=plan.stages[-1].only or None)
        top = ep.top_transitions
        out.append({
            "scene": scene, "goal": ep.goal, "reward": float(ep.reward), "transitions": len(top),
            "path": [{"state": list(t.state), "action": t.action_text,
                      "binding": [list(p) for p in t.binding], "next": list(t.next_state)}
                     for t in top],
        })
    return out
