"""Property-based fuzzing of every parser: a mutated file gives a result or a ValueError naming the
file, never another exception, a crash or a hang (issue 13). benchmarks/fuzz.py runs the same with
many more inputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tests.reliability.fuzz_targets import REGRESSIONS, TARGETS, run_one

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("target", TARGETS, ids=[t.name for t in TARGETS])
def test_parser_survives_mutations(target, tmp_path_factory) -> None:
    folder = tmp_path_factory.mktemp(target.name)

    @settings(max_examples=40, deadline=5000, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
    @given(st.lists(st.integers(0, 2**16), min_size=40, max_size=40))
    def check(choices) -> None:
        problem = run_one(target, folder / "case", choices)
        assert problem is None, problem

    check()


def test_unmutated_samples_parse() -> None:
    """The samples themselves are valid, so the mutations start from files the parsers accept."""
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        for target in TARGETS:
            folder = Path(tmp) / target.name
            folder.mkdir()
            target.parse(target.make(folder))


def test_regression_inputs_fail_fast_with_a_clear_error(tmp_path) -> None:
    """The inputs that once hung (issue 17: a Strecha .camera with -inf in R sent LAPACK's SVD into an
    endless loop) or leaked another exception now raise a ValueError naming the file and the problem.
    They run in a child process with a timeout, so a hang fails this test instead of freezing the run."""
    code = ("import json, sys; from pathlib import Path; from tests.reliability.fuzz_targets import "
            "check_regressions; print(json.dumps(check_regressions(Path(sys.argv[1]))))")
    try:
        done = subprocess.run([sys.executable, "-c", code, str(tmp_path)], cwd=ROOT, capture_output=True,
                              text=True, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the {len(REGRESSIONS)} regression inputs did not finish within 60 s (a parser hangs)")
    assert done.returncode == 0, done.stderr[-2000:]
    problems = json.loads(done.stdout.strip().splitlines()[-1])
    assert problems == [], "\n".join(problems)
