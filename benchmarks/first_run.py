"""The first run after a fresh install: ``photogram demo`` on a cold numba kernel cache, then again warm (issue 17).

By default a fresh virtual environment is made in a temporary folder and the package is installed
there with its base dependencies only (what ``make demo`` installs; pip downloads from PyPI, its own
cache makes a second time faster); ``--venv PATH`` reuses an existing environment instead. Either
way the kernel cache starts empty (``NUMBA_CACHE_DIR`` points at a new temporary folder, so no other
checkout's cache is touched), ``photogram demo`` runs once cold and once warm, with progress bars
forced on, and its stderr is read as it comes to time:

* the first matched pair (the matching bar reaching 1), the "compiling kernels" notice;
* the longest silence: the longest gap between two pieces of output (the targets: at most 10 s).

Run: ``python benchmarks/first_run.py [--venv PATH] [--runs-warm N]``; the last line is
``RESULT first_run_seconds=… warm_run_seconds=… first_pair_seconds=… warm_first_pair_seconds=…
longest_silence_seconds=… install_seconds=…`` (install_seconds is 0 with ``--venv``).
"""

from __future__ import annotations

import argparse
import itertools
import os
import re
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
_FIRST_PAIR = re.compile(r"matching:\s+\d+%\|.*?\|\s*([1-9]\d*)/\d+")


def make_venv(where: Path) -> float:
    """A fresh venv with ``pip install -e REPO`` (base dependencies only); returns the seconds it took."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "venv", str(where)], check=True)
    py = str(where / "bin" / "python")
    subprocess.run([py, "-m", "pip", "install", "--quiet", "--upgrade", "pip"], check=True)
    subprocess.run([py, "-m", "pip", "install", "--quiet", "-e", str(REPO)], check=True)
    return time.perf_counter() - start


def run_demo(venv: Path, cache_dir: Path, warm_up: bool = True) -> dict:
    """One ``photogram demo`` with the kernel cache in ``cache_dir``: seconds in total (and CPU seconds
    of the whole process tree), to the first matched pair and to the compile notice, the longest gap
    between output, and the output itself. ``warm_up=False``: no kernel warm-up (the old behaviour)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), PHOTOGRAM_PROGRESS="1", PYTHONUNBUFFERED="1",
               PHOTOGRAM_WARM_KERNELS="1" if warm_up else "0")
    env.pop("NUMBA_DISABLE_JIT", None)
    command = [str(venv / "bin" / "photogram"), "demo"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    events: list[tuple[float, str]] = []  # complete lines (a bar's \r-separated redraws count as lines)
    arrivals: list[float] = []  # every piece of output, complete or not
    lock = threading.Lock()

    def reader(stream) -> None:
        buffer = b""
        while True:
            chunk = os.read(stream.fileno(), 4096)
            if not chunk:
                break
            now = time.perf_counter() - start
            buffer += chunk
            pieces = re.split(rb"[\r\n]", buffer)
            buffer = pieces.pop()
            with lock:
                arrivals.append(now)
                events.extend((now, p.decode(errors="replace")) for p in pieces if p.strip())
        with lock:
            if buffer.strip():
                events.append((time.perf_counter() - start, buffer.decode(errors="replace")))

    threads = [threading.Thread(target=reader, args=(s,), daemon=True) for s in (proc.stdout, proc.stderr)]
    for t in threads:
        t.start()
    code = proc.wait()
    total = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    for t in threads:
        t.join()
    events.sort(key=lambda e: e[0])
    text = [line for _, line in events]
    if code != 0:
        raise RuntimeError(f"photogram demo failed ({code}):\n" + "\n".join(text[-30:]))
    first_pair = next((t for t, line in events if _FIRST_PAIR.search(line)), float("nan"))
    compiling = next((t for t, line in events if "compiling kernels, first run only" in line), None)
    times = [0.0, *sorted(arrivals), total]
    silence, silence_at = max((b - a, a) for a, b in itertools.pairwise(times))
    return {"total": total, "cpu": cpu, "first_pair": first_pair, "compiling_notice": compiling, "silence": silence,
            "silence_at": silence_at, "lines": [line for line in text if "%|" not in line]}


def _summary(label: str, run: dict) -> str:
    notice = "none" if run["compiling_notice"] is None else f"at {run['compiling_notice']:.1f} s"
    return (f"{label}: total {run['total']:.1f} s (CPU {run['cpu']:.1f} s), first pair at {run['first_pair']:.1f} s, "
            f"compile notice {notice}, "
            f"longest silence {run['silence']:.1f} s (from {run['silence_at']:.1f} s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--venv", type=Path, default=None,
                        help="reuse this virtual environment (default: a fresh one in a temporary folder)")
    parser.add_argument("--runs-warm", type=int, default=1, help="warm runs after the cold one (the median counts)")
    parser.add_argument("--baseline", action="store_true",
                        help="also a cold run without the kernel warm-up (PHOTOGRAM_WARM_KERNELS=0: every "
                             "process compiles at first use), side by side")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="photogram-first-run-") as tmp:
        tmp = Path(tmp)
        install = 0.0
        venv = args.venv
        if venv is None:
            venv = tmp / "venv"
            print(f"fresh venv in {venv}: pip install -e {REPO} (base dependencies, as `make demo`)", flush=True)
            install = make_venv(venv)
            print(f"  install {install:.1f} s", flush=True)
        print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} (shared: timings are noisy)")
        baseline = None
        if args.baseline:
            (tmp / "cache-baseline").mkdir()
            baseline = run_demo(venv, tmp / "cache-baseline", warm_up=False)
            print(_summary("cold, no warm-up (baseline)", baseline), flush=True)
        cache = tmp / "numba-cache"
        cache.mkdir()
        cold = run_demo(venv, cache)
        print(_summary("cold (empty kernel cache)", cold), flush=True)
        for line in cold["lines"]:
            print("    | " + line)
        warm_runs = []
        for _ in range(max(1, args.runs_warm)):
            warm_runs.append(run_demo(venv, cache))
            print(_summary("warm", warm_runs[-1]), flush=True)
        warm_runs.sort(key=lambda r: r["total"])
        warm = warm_runs[len(warm_runs) // 2]
        for line in warm["lines"]:
            print("    | " + line)
    extra = (f" baseline_first_run_seconds={baseline['total']:.1f} baseline_cpu_seconds={baseline['cpu']:.1f}"
             if baseline else "")
    print(f"RESULT first_run_seconds={cold['total']:.1f} warm_run_seconds={warm['total']:.1f} "
          f"first_pair_seconds={cold['first_pair']:.1f} warm_first_pair_seconds={warm['first_pair']:.1f} "
          f"longest_silence_seconds={cold['silence']:.1f} first_run_cpu_seconds={cold['cpu']:.1f} "
          f"install_seconds={install:.1f}{extra}")


if __name__ == "__main__":
    main()
