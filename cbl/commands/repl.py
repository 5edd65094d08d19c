"""an interactive session: type declarations, check them at once, run actions and programs live

Reads from a terminal with highlighting, completion and history, or line by line from a pipe
(exit status 1 if any line failed). :help inside lists the commands.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cbl.commands import seed
from cbl.errors import CblUsageError


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", nargs="?", help="a .cbl file to load first")
    p.add_argument("--plant", default="mujoco", choices=("mujoco", "kinematic", "planar"),
                   help="the plant :scene and :run use, made at the first of them (default mujoco)")
    p.add_argument("--scene", metavar="NAME", help="the scene the plant starts in")
    p.add_argument("--seed", type=seed, default=0, help="seed of the scenes' draws and of learning")
    p.add_argument("--record", metavar="FILE.rrd", help="record the runs to Rerun (as :record)")
    p.add_argument("--action-ticks", type=int, default=3000, metavar="N",
                   help="tick budget of one action run by :run ACTION (default 3000)")


def run(args: argparse.Namespace) -> int:
    from cbl.repl import main

    if args.file is not None and not Path(args.file).is_file():
        raise CblUsageError(f"no such file: {args.file}")
    if args.action_ticks < 1:
        raise CblUsageError(f"--action-ticks must be at least 1, not {args.action_ticks}")
    return main(args.file, plant=args.plant, scene=args.scene, seed=args.seed,
                record=args.record, action_ticks=args.action_ticks,
                debug=bool(getattr(args, "debug", False)))
