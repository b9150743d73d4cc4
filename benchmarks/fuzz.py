"""A long fuzz run of every photogram parser (the targets of tests/reliability/fuzz_targets.py).

Each input is a seeded random mutation (truncation, bit flips, inserted bytes and tokens, deleted or
duplicated lines, changed digits) of a valid sample. A parser must return or raise a ValueError naming
the file; anything else (another exception, a crash of the process, an input that runs past
--input-timeout, a parser that runs past --timeout) counts as unhandled. Each target runs in a child
process so that a crash in native code is caught and counted; the child reports each input before it
parses it, so a hang or a crash names the seed and the input index, and the mutated bytes are saved to
a file for the regression test. After a hang or a crash a fresh child goes on from the next input.

Target k (its index in TARGETS) uses the seed k: input i of a target is the i-th draw of 40 integers
from ``random.Random(k)``, so ``--targets strecha-camera --start 1636 --inputs 1637`` replays one input.

    python benchmarks/fuzz.py [--inputs 3000] [--input-timeout 10] [--timeout 600] [--targets a,b]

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

from tests.reliability.fuzz_targets import TARGETS, mutate, run_one

_STARTUP_S = 120.0  # seconds a fresh child may take to import photogram before its first input


def _choices(seed: int, index: int) -> list[int]:
    """The 40 integers that drive input ``index`` of the target seeded ``seed``."""
    rng = random.Random(seed)
    for _ in range(index):
        for _ in range(40):
            rng.randrange(1 << 16)
    return [rng.randrange(1 << 16) for _ in range(40)]


def _fuzz(name: str, start: int, stop: int, seed: int, conn) -> None:
    """Child process: inputs ``start``..``stop - 1``; sends ("start", i) before and ("done", i, problem)
    after each one, so the parent knows which input a hang or a crash happened on."""
    target = next(t for t in TARGETS if t.name == name)
    rng = random.Random(seed)
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(stop):
            choices = [rng.randrange(1 << 16) for _ in range(40)]
            if i < start:
                continue
            conn.send(("start", i))
            conn.send(("done", i, run_one(target, Path(tmp) / "case", choices)))
    conn.send(("end",))
    conn.close()


def _save_input(target_index: int, index: int, hang_dir: Path) -> Path:
    """Write the mutated bytes of one input to ``hang_dir`` and return the file."""
    target = TARGETS[target_index]
    with tempfile.TemporaryDirectory() as tmp:
        sample = target.make(Path(tmp))
        data = mutate(sample.read_bytes(), _choices(target_index, index))
        name = sample.name
    hang_dir.mkdir(parents=True, exist_ok=True)
    out = hang_dir / f"{target.name}-seed{target_index}-input{index}-{name}"
    out.write_bytes(data)
    return out


def fuzz_target(k: int, inputs: int, input_timeout: float, timeout: float, hang_dir: Path, start: int = 0
                ) -> tuple[int, list[str]]:
    """Run inputs ``start``..``inputs - 1`` of target ``k``; (inputs done, descriptions of the unhandled
    ones, each naming the seed and the input)."""
    target = TARGETS[k]
    context = multiprocessing.get_context("spawn")
    deadline = time.perf_counter() + timeout
    done, problems, next_input = 0, [], start
    while next_input < inputs:
        receive, send = context.Pipe(duplex=False)
        proc = context.Process(target=_fuzz, args=(target.name, next_input, inputs, k, send))
        proc.start()
        send.close()
        current, started, finished, booted = None, time.perf_counter(), False, False
        while True:
            # the child's start-up (spawn + imports) may take longer than one input
            limit = input_timeout if booted else max(input_timeout, _STARTUP_S)
            wait = min(limit - (time.perf_counter() - started), deadline - time.perf_counter())
            if wait <= 0 or not receive.poll(wait):
                if time.perf_counter() >= deadline or not booted:
                    label = f"input {current}" if current is not None else "start-up"
                    problems.append(f"{target.name}: {'parser time bound' if booted else 'start-up bound'} "
                                    f"{timeout if booted else limit:.0f} s reached at {label} (seed {k})")
                    next_input = inputs
                else:
                    index = current if current is not None else next_input
                    saved = _save_input(k, index, hang_dir)
                    problems.append(f"{target.name}: HUNG on input {index} (seed {k}) for more than "
                                    f"{input_timeout:g} s; input saved to {saved}")
                    next_input = index + 1
                break
            try:
                message = receive.recv()
            except EOFError:  # the child died (a crash in native code)
                index = current if current is not None else next_input
                proc.join(5)
                saved = _save_input(k, index, hang_dir)
                problems.append(f"{target.name}: CRASHED (exit code {proc.exitcode}) on input {index} (seed {k}); "
                                f"input saved to {saved}")
                next_input = index + 1
                break
            booted = True
            if message[0] == "start":
                current, started = message[1], time.perf_counter()
            elif message[0] == "done":
                done += 1
                if message[2]:
                    problems.append(f"{message[2]} [input {message[1]}, seed {k}]")
                current, started, next_input = None, time.perf_counter(), message[1] + 1
            else:
                finished = True
                break
        if proc.is_alive():
            proc.join(1 if finished else 0)
            if proc.is_alive():
                proc.kill()
                proc.join()
        receive.close()
        if finished:
            break
    return done, problems


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--inputs", type=int, default=3000, help="inputs per parser")
    parser.add_argument("--start", type=int, default=0, help="first input index (to replay one input)")
    parser.add_argument("--input-timeout", type=float, default=10.0,
                        help="seconds one input may take before it counts as hung")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per parser, all inputs together")
    parser.add_argument("--targets", default="", help="comma-separated target names (default: all)")
    parser.add_argument("--hang-dir", type=Path, default=Path(tempfile.gettempdir()) / "photogram-fuzz",
                        help="folder for the inputs that hung or crashed")
    args = parser.parse_args()
    names = [n for n in args.targets.split(",") if n]
    unknown = set(names) - {t.name for t in TARGETS}
    if unknown:
        parser.error(f"unknown targets {sorted(unknown)}; known: {[t.name for t in TARGETS]}")
    total, unhandled, parsers = 0, 0, 0
    for k, target in enumerate(TARGETS):
        if names and target.name not in names:
            continue
        parsers += 1
        start = time.perf_counter()
        done, problems = fuzz_target(k, args.inputs, args.input_timeout, args.timeout, args.hang_dir, args.start)
        total += done
        unhandled += len(problems)
        print(f"{target.name:24s} {done} inputs, {len(problems)} unhandled, {time.perf_counter() - start:.1f} s",
              flush=True)
        for problem in sorted(set(problems))[:5]:
            print(f"    {problem[:300]}", flush=True)
    print(f"RESULT inputs={total} unhandled={unhandled} parsers={parsers}")


if __name__ == "__main__":
    main()
