"""Experiments: independent, seeded trials of one condition, in parallel processes.

Each trial is saved to ``DIR/trials/CONDITION/trial-NNN.json`` after every episode; a killed
run restarted with ``resume`` continues every unfinished trial from its last saved episode.
Workers load the program themselves (plain paths and values cross the process boundary).
"""

from __future__ import annotations

import multiprocessing as mp
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Iterable

from cbl.errors import CblError
from cbl.runtime.params import RunParams


@dataclass(frozen=True)
class TrialJob:
    file: str
    experiment: str
    trial: int
    seed: int
    plant: str
    checkpoint: str
    resume: bool
    episodes: int | None = None
    explore_after: int | None = None
    params: RunParams | None = None  # None: the robot description's for this plant
    plant_options: tuple[tuple[str, Any], ...] = ()


def trial_path(out: Path, condition: str, trial: int) -> Path:
    return out / "trials" / condition / f"trial-{trial:03d}.json"


def job_plan(job: TrialJob, checked: Any) -> tuple[Any, RunParams]:
    """The plan and run parameters of ``job``'s trial (what its checkpoint is compared with)."""
    from cbl.learn.plan import on_plant, plan_of, with_program
    from cbl.plants import run_params

    exp = checked.experiments[job.experiment]
    plan = with_program(plan_of(exp, seed=job.seed, trial=job.trial, episodes=job.episodes),
                        job.file, checked)
    if job.explore_after is not None:
        plan = replace(plan, explore_after=job.explore_after)
    assert checked.robot is not None
    plan = on_plant(plan, checked.robot, job.plant, job.plant_options)
    return plan, job.params or run_params(job.plant, checked.robot)


def run_job(job: TrialJob) -> dict[str, Any]:
    """Run one trial in this process (the worker entry point)."""
    from cbl.lang.load import load_program
    from cbl.learn.trial import run_trial
    from cbl.plants import make_plant

    checked = load_program(job.file)
    plan, params = job_plan(job, checked)
    plant = make_plant(job.plant, checked.robot, **dict(job.plant_options))
    return run_trial(checked, plan, plant, checkpoint=Path(job.checkpoint), resume=job.resume,
                     params=params)


def unresumable(jobs: Iterable[TrialJob], checked: Any) -> list[str]:
    """Why each of ``jobs``' saved trials cannot be resumed (none: all can, or have nothing
    saved), found before any trial runs, so that a refused resume changes nothing."""
    from cbl.learn.trial_file import check_resume

    out = []
    for job in jobs:
        path = Path(job.checkpoint)
        if job.resume and path.exists():
            try:
                check_resume(path, *job_plan(job, checked))
            except CblError as e:
                out.append(f"{job.experiment} trial {job.trial}: {e.render()}")
    return out


def unfinished(jobs: Iterable[TrialJob]) -> tuple[list[str], list[str]]:
    """``CONDITION/trial-NNN.json`` of each of ``jobs``' saved trials that did not finish, and
    of those that cannot be read as trials (with why): neither is replaced by a new run, as
    ``cbl run`` keeps a progress file it cannot read (an empty file holds nothing to lose)."""
    from cbl.learn.trial_file import load_trial

    stopped, unreadable = [], []
    for job in jobs:
        path = Path(job.checkpoint)
        if path.is_file() and path.stat().st_size > 0:
            name = f"{path.parent.name}/{path.name}"
            try:
                if not load_trial(path)["done"]:
                    stopped.append(name)
            except CblError as e:
                unreadable.append(f"{name} ({e.message.removeprefix(str(path) + ': ')})")
    return stopped, unreadable


def earlier_outputs(out: Path, jobs: Iterable[TrialJob], conditions: Iterable[str]) -> list[str]:
    """What ``out`` holds of earlier runs that this run's report is not of: trial files that are
    none of ``jobs``' (a run of more trials, another condition), and the report folders of
    conditions other than ``conditions``, as paths relative to ``out``."""
    ours = {Path(j.checkpoint).resolve() for j in jobs}
    names = set(conditions)
    found = [f"{f.relative_to(out)}" for f in sorted(out.glob("trials/*/trial-*.json"))
             if f.resolve() not in ours]
    found += [f"{d.name}/" for d in sorted(out.iterdir())
              if d.is_dir() and d.name not in names and d.name != "trials"
              and (d / "policy.json").is_file()]
    return found


def _safe(job: TrialJob) -> tuple[TrialJob, dict[str, Any] | None, str]:
    try:
        return job, run_job(job), ""
    except CblError as e:
        return job, None, e.render()
    except KeyboardInterrupt:
        return job, None, "interrupted"


def _worker_start(parent: int) -> None:
    """A worker ends with the run that started it: killed with ``kill -9``, ``cbl learn`` could
    not stop its workers, and they ran on, writing trial files, beside a ``--resume`` that the
    lock (which went with the parent) let in. On Linux the kernel kills a worker whose parent
    dies (``PR_SET_PDEATHSIG``); one whose parent is already gone ends at once."""
    try:
        import ctypes
        import signal

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # (not Linux: the workers end with their trials)
        pass
    if os.getppid() != parent:
        os._exit(1)


def run_jobs(jobs: list[TrialJob], n_jobs: int,
             on_done: Callable[[TrialJob, dict[str, Any] | None, str], None]) -> None:
    """Run ``jobs`` on ``n_jobs`` processes (1: in this process), reporting each as it ends."""
    if n_jobs <= 1 or len(jobs) <= 1:
        for job in jobs:  # (in this process a Ctrl-C stops the run, not only this trial)
            try:
                on_done(job, run_job(job), "")
            except CblError as e:
                on_done(job, None, e.render())
        return
    ctx = mp.get_context("spawn")  # no inherited MuJoCo or Rerun state in the workers
    with ctx.Pool(min(n_jobs, len(jobs)), initializer=_worker_start, initargs=(os.getpid(),)) as pool:
        for job, doc, err in pool.imap_unordered(_safe, jobs):
            on_done(job, doc, err)


def jobs_for(file: str, experiment: str, trials: Iterable[int], *, seed: int, plant: str,
             out: Path, resume: bool, episodes: int | None = None,
             explore_after: int | None = None, condition: str | None = None,
             params: RunParams | None = None,
             plant_options: tuple[tuple[str, Any], ...] = ()) -> list[TrialJob]:
    cond = condition or experiment
    return [TrialJob(file, experiment, t, seed, plant, str(trial_path(out, cond, t)), resume,
                     episodes, explore_after, params, plant_options) for t in trials]
