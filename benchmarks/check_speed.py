"""How long `cbl check programs/reach_touch.cbl` takes beside a bare `python -c "import lark"`.

Both run as fresh processes (what a user waits for); each figure is the median of several
runs. The target is a ratio of at most 4.

    python benchmarks/check_speed.py [--runs N]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path
import _args  # benchmarks/_args.py: the shared argument types

REPO = Path(__file__).resolve().parents[1]
TARGET = 4.0


def once(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=REPO, capture_output=True)
    elapsed = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{r.stderr.decode()}")
    return elapsed


def medians(a: list[str], b: list[str], runs: int) -> tuple[float, float]:
    """Alternate the two commands so that load on the machine hits both alike."""
    ta, tb = [], []
    for _ in range(runs):
        ta.append(once(a))
        tb.append(once(b))
    return statistics.median(ta), statistics.median(tb)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=_args.positive, default=9)
    runs = ap.parse_args().runs
    py = sys.executable
    check = [py, "-m", "cbl.cli", "check", "-q", "programs/reach_touch.cbl"]
    once(check)  # warm lark's grammar cache and the file system
    lark, cbl = medians([py, "-c", "import lark"], check, runs)
    print(f"python -c 'import lark'            {lark * 1000:7.1f} ms (median of {runs})")
    print(f"cbl check programs/reach_touch.cbl {cbl * 1000:7.1f} ms (median of {runs})")
    print(f"ratio                              {cbl / lark:7.2f}  (target <= {TARGET:g})")


if __name__ == "__main__":
    main()
