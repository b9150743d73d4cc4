"""The numba warm-up: the kernel groups name real kernels with the right arity, a cold cache is
compiled once with the "compiling kernels" notice, and a warm one is silent (issue 17)."""

from __future__ import annotations

import inspect
import os
import subprocess
import sys

import pytest

from photogram import _kernels
from photogram._kernels import KERNEL_GROUPS, NOTICE, TASK_KERNELS, kernel_groups_for

numba = pytest.importorskip("numba")


def test_groups_name_kernels_with_matching_signatures() -> None:
    from numba.core.registry import CPUDispatcher

    for group, entries in KERNEL_GROUPS.items():
        for module, name, args, cost in entries:
            kernel = _kernels._dispatcher(module, name)
            assert isinstance(kernel, CPUDispatcher), f"{group}: photogram.{module}.{name} is not a numba kernel"
            params = inspect.signature(kernel.py_func).parameters
            assert len(params) == len(args), f"{group}: {module}.{name} takes {len(params)} arguments, not {len(args)}"
            assert len(_kernels._arg_types(args)) == len(args) and cost > 0
    assert set(_kernels.RECONSTRUCTION_GROUPS) <= set(KERNEL_GROUPS)
    for groups in TASK_KERNELS.values():
        assert set(groups) <= set(KERNEL_GROUPS)
    from photogram.features.pair_matching import match_and_verify

    assert kernel_groups_for(match_and_verify) == ("matching", "two_view")
    assert kernel_groups_for(len) == ()
    with pytest.raises(ValueError, match="unknown kernel group"):
        _kernels.missing_kernels(["no-such-group"])


def _run(code: str, cache_dir, **env) -> subprocess.CompletedProcess:
    environ = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "PHOTOGRAM_"))}
    environ.update(NUMBA_CACHE_DIR=str(cache_dir), **env)
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=environ, timeout=600,
                          check=True)


def test_cold_cache_compiles_once_and_says_so_then_warm_is_silent(tmp_path) -> None:
    # the small union-find kernels: a real compile, a few seconds; two helper processes
    code = ("from photogram._kernels import KERNEL_GROUPS, warm_kernels, missing_kernels\n"
            "KERNEL_GROUPS['test'] = tuple(e for e in KERNEL_GROUPS['mapping'] if e[0] == 'sfm.tracks')\n"
            "print('compiled', warm_kernels(['test'], processes=2))\n"
            "print('missing', len(missing_kernels(['test'])))\n")
    first = _run(code, tmp_path)
    assert first.stderr.count(NOTICE) == 1, first.stderr
    assert "missing 0" in first.stdout and "compiled 0" not in first.stdout
    second = _run(code, tmp_path)
    assert NOTICE not in second.stderr and "compiled 0" in second.stdout, second.stderr


def test_a_kernel_compiled_at_first_use_says_so_once(tmp_path) -> None:
    code = ("import numpy as np\n"
            "from photogram.executor import InProcessExecutor\n"
            "from photogram.sfm import tracks\n"
            "list(InProcessExecutor().map(len, ['ab']))\n"  # the executors install the notice
            "parent = np.arange(4)\n"
            "tracks._roots(parent); tracks._roots(parent)\n")
    first = _run(code, tmp_path)
    assert first.stderr.count(NOTICE) == 1, first.stderr
    assert NOTICE not in _run(code, tmp_path).stderr  # loaded from the cache: nothing to say


def test_warm_up_can_be_switched_off(tmp_path) -> None:
    code = "from photogram._kernels import warm_kernels\nprint('compiled', warm_kernels(['matching']))\n"
    run = _run(code, tmp_path, PHOTOGRAM_WARM_KERNELS="0")
    assert "compiled 0" in run.stdout and NOTICE not in run.stderr
