"""The executor interface: results in item order from this process and from a local process pool;
Dask is exercised on real images in test_dask.py."""

from __future__ import annotations

from photogram.executor import InProcessExecutor, LocalExecutor, resolve_executor, use_executor

_STATE = {}


def _init(offset):
    _STATE["offset"] = offset


def _work(x, y):
    return x * 10 + y + _STATE["offset"]


def test_in_process_and_pool_give_the_same_ordered_results():
    items, others = list(range(20)), list(range(20, 40))
    expected = [x * 10 + y + 5 for x, y in zip(items, others, strict=True)]
    assert list(InProcessExecutor().map(_work, items, others, initializer=_init, initargs=(5,))) == expected
    got = list(LocalExecutor(2).map(_work, items, others, initializer=_init, initargs=(5,), chunksize=3))
    assert got == expected


def test_resolve_and_use_executor():
    assert isinstance(resolve_executor(None, 1, 100), InProcessExecutor)
    assert isinstance(resolve_executor(None, 2, 2, min_parallel=4), InProcessExecutor)
    assert isinstance(resolve_executor(None, 2, 100), LocalExecutor)
    mine = InProcessExecutor()
    with use_executor(mine):
        assert resolve_executor(None, 2, 100) is mine
    assert resolve_executor(None, 2, 100) is not mine
