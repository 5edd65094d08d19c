"""ask a learned procedural policy which resources it binds in a context"""

from __future__ import annotations

import argparse
import math
import re

from cbl.errors import CblUsageError, did_you_mean


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("policy", help="a policy.json written by cbl learn or cbl run --save-policy")
    p.add_argument("action", help="an abstract action as learned (e.g. 'reach', or "
                                  "'touch(f, hand) <| reach(x, arm)')")
    p.add_argument("context", nargs="*", metavar="FEATURE=VALUE",
                   help="the context features the policy's tree reads (its program's `procedural "
                        "tree(features = [...])`), e.g. position=0.5,-0.3,0.8 velocity=0,0.2,0 "
                        "volume=0.0005; a feature not given reads as not perceived, as when the "
                        "object is out of view")
    p.add_argument("--robot", help="the robot (a name or a robot folder) the policy was learned on (default: from the policy)")


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from cbl.learn.procedural import ProceduralPolicy
    from cbl.learn.store import load_policy
    from cbl.robot import robot_by_name

    policy = load_policy(args.policy)
    if not policy.get("procedural"):
        raise CblUsageError(f"{args.policy} holds no procedural policy")
    from pathlib import Path

    from cbl.robot import load_robot

    name = args.robot or policy["meta"].get("robot", "dexter")
    robot = load_robot(name) if Path(name).is_dir() else robot_by_name(name, near=Path.cwd())
    proc = ProceduralPolicy.from_json(policy["procedural"], robot, np.random.default_rng(0))
    key = _action_key(args.action, list(proc.models))
    context = _context(args.context, proc.features, robot)
    scores = proc.scores(key, context)
    if not scores:
        raise CblUsageError(f"no binding of '{key}' is possible")
    binding, p = scores[0]
    for slot, resource in binding.items():
        print(f"{slot}={resource}")
    return 0


def _action_key(name: str, keys: list[str]) -> str:
    """A learned objective (``reach`` or ``reach(x, arm)``), or a composite of learned
    objectives (``touch <| reach``; ranked by the product of theirs)."""
    if name in keys:
        return name
    spaced = {re.sub(r"\s+", "", k): k for k in keys}  # reach(x,arm) is reach(x, arm)
    tight = re.sub(r"\s+", "", name)
    if tight in spaced:
        return spaced[tight]
    parts = [p.strip() for p in name.split("<|")]
    if len(parts) > 1:  # each part as a single name ('touch <| reach' works too)
        got = [_action_key(p, keys) for p in parts]
        if len(set(got)) < len(got):
            raise CblUsageError(f"'{name}': a composite joins different objectives")
        return " <| ".join(got)
    single = [k for k in keys if k.startswith(f"{name}(")]
    if len(single) == 1:
        return single[0]
    if single:
        raise CblUsageError(f"'{name}' names several learned actions; name one: "
                            + "; ".join(single))
    raise CblUsageError(f"no learned action '{name}'{did_you_mean(name, keys)}"
                        + ("" if keys else " (the policy has none)"))


def _context(items: list[str], features: tuple[str, ...], robot) -> dict[str, object]:
    ctx: dict[str, object] = {f: None for f in features}
    given: set[str] = set()
    for item in items:
        k, eq, v = item.partition("=")
        if not eq or not k:
            raise CblUsageError(f"context '{item}': write FEATURE=VALUE")
        if k in given:
            raise CblUsageError(f"context feature '{k}' is given twice")
        given.add(k)
        if k not in features:
            if k in robot.features:  # the robot's, but not one this tree was learned on
                raise CblUsageError(f"the policy's tree does not read '{k}': it reads "
                                    f"{', '.join(features)}")
            raise CblUsageError(f"unknown context feature '{k}'{did_you_mean(k, list(features))}")
        f = robot.features[k]
        if f.kind == "discrete":
            if v not in f.values:
                raise CblUsageError(f"{k}={v}: '{k}' is one of {', '.join(f.values)}")
            ctx[k] = v
        else:
            try:
                nums = [float(x) for x in v.split(",")]
            except ValueError:
                raise CblUsageError(f"{k}={v}: '{k}' takes {f.dim} number(s) separated by commas") from None
            if len(nums) != f.dim:
                raise CblUsageError(f"{k}={v}: '{k}' takes {f.dim} number(s), not {len(nums)}")
            if any(math.isinf(x) for x in nums):
                raise CblUsageError(f"{k}={v}: '{k}' takes finite numbers (leave a feature out, "
                                    "or write nan, for one not perceived)")
            ctx[k] = nums
    return ctx
