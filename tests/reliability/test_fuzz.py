"""Property-based fuzzing of every parser: a mutated file gives a result or a ValueError naming the
file, never another exception, a crash or a hang (issue 13). benchmarks/fuzz.py runs the same with
many more inputs."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tests.reliability.fuzz_targets import TARGETS, run_one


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
