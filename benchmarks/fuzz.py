"""A long fuzz run of every photogram parser (the targets of tests/reliability/fuzz_targets.py).

Each input is a seeded random mutation (truncation, bit flips, inserted bytes and tokens, deleted or
duplicated lines, changed digits) of a valid sample. A parser must return or raise a ValueError naming
the file; anything else (another exception, a crash of the process, a hang past --timeout) counts as
unhandled. Each target runs in a child process so that a crash in native code is caught and counted.

    python benchmarks/fuzz.py [--inputs 3000] [--timeout 10]

Last line: ``RESULT inputs=… unhandled=… parsers=…``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import random
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.reliability.fuzz_targets import TARGETS, run_one


def _fuzz(name: str, inputs: int, seed: int, queue) -> None:
    target = next(t for t in TARGETS if t.name == name)
    rng = random.Random(seed)
    problems = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(inputs):
            problem = run_one(target, Path(tmp) / "case", [rng.randrange(1 << 16) for _ in range(40)])
            if problem:
                problems.append(problem)
    queue.put((inputs, problems))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=3000, help="inputs per parser")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per parser before it counts as hung")
    args = parser.parse_args()
    context = multiprocessing.get_context("spawn")
    total, unhandled = 0, 0
    for k, target in enumerate(TARGETS):
        queue = context.Queue()
        start = time.perf_counter()
        proc = context.Process(target=_fuzz, args=(target.name, args.inputs, k, queue))
        proc.start()
        proc.join(args.timeout)
        if proc.is_alive():
            proc.kill()
            print(f"{target.name:24s} HUNG after {args.timeout:.0f} s")
            unhandled += 1
            continue
        if proc.exitcode != 0 or queue.empty():
            print(f"{target.name:24s} CRASHED (exit code {proc.exitcode})")
            unhandled += 1
            continue
        done, problems = queue.get()
        total += done
        unhandled += len(problems)
        print(f"{target.name:24s} {done} inputs, {len(problems)} unhandled, {time.perf_counter() - start:.1f} s")
        for problem in sorted(set(problems))[:3]:
            print(f"    {problem[:200]}")
    print(f"RESULT inputs={total} unhandled={unhandled} parsers={len(TARGETS)}")


if __name__ == "__main__":
    main()
