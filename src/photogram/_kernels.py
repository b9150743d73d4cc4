"""The numba kernels of the hot path: compiled once, in parallel, before the worker processes start.

numba compiles a kernel at its first call and, with ``cache=True``, writes the machine code to disk
(``__pycache__`` beside the source, or a user-wide cache directory when the package folder is not
writable, or ``NUMBA_CACHE_DIR``); later processes load it in milliseconds. On a cold cache every
process compiles what it calls: the matching workers each compiled the same two-view kernels at the
same time (minutes on two cores, with nothing on screen).

:func:`warm_kernels` compiles the kernels of the named groups that the disk cache lacks, with the
signatures the pipeline calls them with (:data:`KERNEL_GROUPS`), spread over a few processes (each
kernel compiled by one of them), and says so on screen ("compiling kernels, first run only"); the
workers then load the cached code. When the cache is complete it only reads the cache indexes (a few
milliseconds per kernel) and prints nothing. :func:`install_compile_notice` prints the same notice,
once per process, when any other photogram kernel compiles lazily (a path not listed here).
"""

from __future__ import annotations

import importlib
import logging
import multiprocessing
import os
import threading
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

logger = logging.getLogger(__name__)

# --------------------------------------------------------------------------------- the kernel groups
# Each entry: (module under photogram, function, argument types, relative compile cost). Argument
# types are numba type strings (C-contiguous arrays; "ro2"/"ro1": read-only float64 arrays, as the
# frozen Rigid3 poses pass them). They are the types the pipeline calls the kernels with (a call with
# other types compiles one more specialisation lazily, with the notice). Costs order the work (largest
# first) and come from profiling a cold demo; they only affect how well the processes are balanced.

_F1, _F2, _F3 = "float64[::1]", "float64[:, ::1]", "float64[:, :, ::1]"
_I1, _I2 = "int64[::1]", "int64[:, ::1]"
_S2, _S3 = "float32[:, ::1]", "float32[:, :, ::1]"
# PatchMatch's per-level arrays (ref, srcs, sizes, M, b, K_r^-1) and the geometric term's (source depth
# maps, their sizes, Mb, bb, λ, ψ_max; placeholders in the photometric round): photogram.dense.patchmatch
_PM_LEVEL = (_S2, _S3, _I2, _F3, _F2, _F2)
_PM_GEOM = (_S3, _I2, _F3, _F2, "float64", "float64")
_RO2 = "Array(float64, 2, 'C', readonly=True)"
_RO1 = "Array(float64, 1, 'C', readonly=True)"

KERNEL_GROUPS: dict[str, tuple[tuple[str, str, tuple[str, ...], float], ...]] = {
    "matching": (
        ("features.matching", "_scan_tile",
         ("float32[:, ::1]", "float32[::1]", "float32[::1]", "int64", "int64", _I1, _F1, _F1, _F1, _I1, _F1), 1.0),
    ),
    "two_view": (
        ("geometry.relative_pose", "_essential_search",
         (_F2, _F2, _I2, "int64", "int64", "float64", "float64", "float64", _I2, _F2), 30.0),
        ("geometry.relative_pose", "_fundamental_search",
         (_F2, _F2, _I2, "int64", "int64", "float64", "float64", _F2), 30.0),
        ("geometry.homography", "_homography_search",
         (_F2, _F2, _I2, "int64", "float64", "float64", "float64", "float64", "float64"), 12.0),
        ("geometry.epipolar", "seven_point", (_F2, _F2, _F2), 30.0),
        ("geometry.homography", "_symmetric_normal_equations",
         (_F2, _F2, _F2, _F2, _F2, "float64", "float64", "int64", "float64", "boolean"), 4.0),
        ("geometry.epipolar", "fundamental_and_jacobian", (_F2, _F2, "float64"), 2.0),
        ("geometry.epipolar", "_fundamental_retract", (_F2, _F2, "float64", _F1), 1.0),
        ("geometry._five_point", "five_point_essentials", (_F2, _F2, _I2), 20.0),
        ("geometry.triangulation", "dlt_kernel", (_F3, _F3, _F2, _I1), 14.0),
        ("geometry.homography", "_minimal_homography", (_F2, _F2, "float64", "float64", "float64"), 12.0),
        ("geometry.epipolar", "poses_from_essentials", (_F3, _F2, _F2, _F2), 8.0),
        ("geometry.epipolar", "_essential_pose_jacobian", (_RO2, _RO1), 6.0),
        ("geometry.epipolar", "sampson_normal_equations", (_F2, _F2, _F2, _F2, "float64", "int64", "float64"), 4.0),
        ("geometry.epipolar", "_relative_pose_retract", (_RO2, _RO1, _F1), 3.0),
        ("geometry.epipolar", "sampson_abs", (_F2, _F2, _F2), 2.0),
        ("geometry.epipolar", "_ray_depths", (_RO2, _RO1, _F2, _F2), 2.0),
        ("geometry.epipolar", "sampson_msac", (_F2, _F2, _F2, "float64", "float64"), 1.0),
        ("geometry.epipolar", "sampson_cost", (_F2, _F2, _F2, "float64", "int64", "float64"), 1.0),
        ("geometry.homography", "_transfer_msac", (_F2, _F2, "boolean", _F2, _F2, "float64"), 1.0),
        ("geometry.relative_pose", "_essential_of", (_F2, _F1), 1.0),
        ("geometry.relative_pose", "_essential_of", (_RO2, _RO1), 1.0),
    ),
    "mapping": (
        ("geometry.absolute_pose", "_p3p_sample", (_F2, _F2, _I1), 17.0),
        ("geometry.absolute_pose", "_pose_lm",
         (_F2, _F1, _F2, _F2, _I1, _F2, "boolean", "float64", "int64", "float64", "int64", "float64"), 15.0),
        ("geometry.triangulation", "dlt_kernel", (_F3, _F3, _F2, _I1), 14.0),
        ("ba.schur", "reduced_camera_system",
         (_F2, _F1, _F3, _I2, _F3, _I1, _I1, _I1, "int64", "int64", "float64", "float64", "float64", _F2, _F1, _F3,
          _F2), 10.0),
        ("ba.schur", "back_substitute", (_F1, _F1, _F3, _I2, _F3, _I1, _I1, _F3, _F2), 2.0),
        ("ba.schur", "point_observation_lists", (_I1, "int64"), 2.0),
        ("ba.schur", "model_cost_decrease", (_F2, _F1, _F3, _I2, _F3, _I1, _F1, _F2), 1.0),
        ("ba.residuals", "_chain_pose_and_point", (_F3, _F2, _F3, "boolean[::1]", _F3, _F3), 2.0),
        ("geometry.absolute_pose", "_reprojection_msac", (_F2, _F2, _F2, "float64", "float64"), 2.0),
        ("geometry.absolute_pose", "_reprojection_errors", (_F2, _F2, _F2, "float64"), 1.0),
        ("sfm.triangulator", "max_track_angles", (_I1, _F2), 2.0),
        ("sfm.tracks", "_union_all", (_I1, _I1, _I1, _I1), 1.0),
        ("sfm.tracks", "_union_consistent", (_I1, _I1, _I1, _I1, "int64"), 1.0),
        ("sfm.tracks", "_roots", (_I1,), 1.0),
        ("sfm.view_graph", "_triangles_kernel", (_I1, _I1, _I1, _I2, _F1, "int64", _I2), 3.0),
    ),
    # the sparse reduced camera system of bundle adjustment (more than 500 images)
    "large_ba": (
        ("ba.sparse_schur", "_fill",
         (_F2, _F1, _F3, _I2, _F3, _I1, _I1, "int64", _F3, _F2, _F1, _F1, _I1, _I1, _F1, _I1, _I1, _I1, _I1, _I1, _I1,
          "int64", _I1, _I1, "int32[:, ::1]"), 6.0),
        ("ba.sparse_schur", "_node_pairs", (_I2, _I1, _I1, _I1, _I1, "int64"), 2.0),
        ("ba.sparse_schur", "_point_tables", (_I2, _I1, _I1, _I1, _I1, _I1, "int64"), 2.0),
        ("ba.sparse_schur", "_scalar_pattern", (_I1, _I1, _I1), 1.0),
    ),
    # what the global mapper adds to "mapping" (``--mapper global``)
    "global_mapping": (
        ("sfm.global_positioning", "_reduced_system",
         (_F2, _F2, _F1, _F1, _I1, _I1, _I1, _I1, "int64", "int64", _F3, _F2, "float64", "float64", "float64",
          "float64"), 8.0),
        ("sfm.global_positioning", "_back_substitute",
         (_F2, _F2, _F2, _F1, _F1, _I1, _I1, _I1, _F3, _F2, _F3, _F1, _F1, "float64"), 3.0),
        ("sfm.global_mapper", "_select_tracks_kernel", (_I1, _I1, _I1, "int64", "int64"), 1.0),
    ),
    # the dense stage's depth maps (photogram.dense.pipeline._depth_task): the plane sweep ...
    "plane_sweep": (
        ("dense.planesweep", "_stack_channels", (_S3, _S2, _S3), 1.0),
        ("dense.planesweep", "_ncc_cost", (_S3, _S2, _S2, "float32", _S2), 1.0),
        ("dense.planesweep", "_aggregate_and_track",
         (_S3, "int32", "int32", _S2, _S2, "int32[:, ::1]", _S2, _S2), 1.0),
    ),
    # ... and PatchMatch, photometric and geometric rounds (the same specialisations)
    "patchmatch": (
        ("dense.patchmatch", "_patchmatch_pass",
         (*_PM_LEVEL, _F2, _F3, _F2, "int64", "int64", "int64", "int64", "float64", "float64", "float64", "float64",
          "float64", "float64", "int64", "float64", "int64", "int64", _I2, *_PM_GEOM, "int64"), 20.0),
        ("dense.patchmatch", "_initial_costs",
         (*_PM_LEVEL, _F2, _F3, "int64", "int64", "int64", "float64", "float64", _F2, *_PM_GEOM), 10.0),
        ("dense.patchmatch", "_forward_backward_errors", (_F2, _F3, _F2, _F3, _F2, _S3, _I2, "float64", _F2), 3.0),
    ),
}
# the groups of a whole reconstruction (photogram demo, photogram reconstruct)
RECONSTRUCTION_GROUPS: tuple[str, ...] = ("matching", "two_view", "mapping")

# the kernel groups a worker task needs, by the task's "module.function" (see photogram.executor)
TASK_KERNELS: dict[str, tuple[str, ...]] = {
    "photogram.features.pair_matching.match_and_verify": ("matching", "two_view"),
    # (dense_reconstruct warms "plane_sweep" alone for the sweep method)
    "photogram.dense.pipeline._depth_task": ("plane_sweep", "patchmatch"),
}

NOTICE = "compiling kernels, first run only"

# ------------------------------------------------------------------------------------------ helpers


def _jit_disabled() -> bool:
    from numba.core import config

    return bool(config.DISABLE_JIT)


def _dispatcher(module: str, name: str):
    return getattr(importlib.import_module(f"photogram.{module}"), name)


def _arg_types(arg_strings: Sequence[str]) -> tuple:
    from numba.core import sigutils

    return tuple(sigutils._parse_signature_string(s) for s in arg_strings)


def _entries(groups: Iterable[str]) -> list[tuple[str, str, tuple[str, ...], float]]:
    """The distinct kernel entries of ``groups`` (unknown names are errors)."""
    seen, out = set(), []
    for group in groups:
        if group not in KERNEL_GROUPS:
            raise ValueError(f"unknown kernel group {group!r}; known: {', '.join(KERNEL_GROUPS)}")
        for entry in KERNEL_GROUPS[group]:
            key = entry[:3]
            if key not in seen:
                seen.add(key)
                out.append(entry)
    return out


def kernel_groups_for(fn) -> tuple[str, ...]:
    """The groups of :data:`TASK_KERNELS` that the worker task ``fn`` needs (empty when none are listed)."""
    return TASK_KERNELS.get(f"{getattr(fn, '__module__', '')}.{getattr(fn, '__qualname__', '')}", ())


def is_cached(dispatcher, arg_types: tuple) -> bool:
    """Whether numba's disk cache (the one this process uses) holds ``dispatcher`` for ``arg_types``,
    or it is compiled in this process already. Reads the cache index only; loads no machine code."""
    if tuple(arg_types) in dispatcher.overloads:
        return True
    cache = getattr(dispatcher, "_cache", None)
    try:
        index = cache._cache_file._load_index()
        key = cache._index_key(tuple(arg_types), dispatcher.targetctx.codegen())
    except Exception:  # a NullCache (cache=False) or another numba's internals: assume not cached
        return False
    return key in index


def cache_location(groups: Iterable[str] = RECONSTRUCTION_GROUPS) -> str | None:
    """The folder numba caches the first kernel of ``groups`` in (for messages), or None."""
    try:
        module, name, _, _ = _entries(groups)[0]
        return str(_dispatcher(module, name)._cache.cache_path)
    except Exception:
        return None


def missing_kernels(groups: Iterable[str]) -> list[tuple[str, str, tuple[str, ...], float]]:
    """The entries of ``groups`` that numba's disk cache lacks (empty when numba's JIT is disabled)."""
    if _jit_disabled():
        return []
    out = []
    for entry in _entries(groups):
        module, name, args, _ = entry
        try:
            if not is_cached(_dispatcher(module, name), _arg_types(args)):
                out.append(entry)
        except Exception as err:  # a renamed kernel: it compiles lazily instead (with the notice)
            logger.debug("kernels: cannot check %s.%s: %s", module, name, err)
    return out


def _compile_one(module: str, name: str, args: tuple[str, ...]) -> tuple[str, float, str | None]:
    """Compile (and write to the disk cache) one kernel for one signature; runs in a helper process."""
    start = time.perf_counter()
    try:
        _dispatcher(module, name).compile(_arg_types(args))
    except Exception as err:  # never fatal: the first real call compiles it (and says so)
        return f"{module}.{name}", time.perf_counter() - start, f"{type(err).__name__}: {err}"
    return f"{module}.{name}", time.perf_counter() - start, None


# -------------------------------------------------------------------------------------- the warm-up

_WARMING = threading.local()


def warm_kernels(groups: Iterable[str] = RECONSTRUCTION_GROUPS, processes: int | None = None) -> int:
    """Compile the kernels of ``groups`` that the disk cache lacks, before worker processes need them.

    Args:
        groups: names of :data:`KERNEL_GROUPS` ("matching", "two_view", "mapping").
        processes: helper processes compiling in parallel (None: one per CPU core, at most 4; 1: in
            this process).
        ``PHOTOGRAM_WARM_KERNELS=0`` in the environment turns the warm-up off (kernels compile at first
        use, in each process, as before; for comparisons).
    Returns:
        The number of kernels compiled (0 when all were cached: then nothing is printed).
    """
    from photogram.progress import ProgressBar, notice

    if os.environ.get("PHOTOGRAM_WARM_KERNELS", "").strip() == "0":  # compile at first use (benchmarks' baseline)
        return 0
    todo = missing_kernels(groups)
    if not todo:
        return 0
    install_compile_notice()
    todo.sort(key=lambda e: -e[3])
    processes = max(1, min(processes or min(os.cpu_count() or 1, 4), len(todo)))
    where = cache_location(groups)
    notice(f"{NOTICE} ({len(todo)} kernels in {processes} process{'es' if processes > 1 else ''}, "
           f"a minute or two; later runs load them from {where or 'the numba cache'})")
    start = time.perf_counter()
    failed = []
    with ProgressBar(len(todo), desc="compiling kernels", unit="kernel", heartbeat=5.0) as bar:
        if processes == 1:
            _WARMING.active = True
            try:
                results = (_compile_one(m, n, a) for m, n, a, _ in todo)
                for name, seconds, error in results:
                    _done(bar, name, seconds, error, failed)
            finally:
                _WARMING.active = False
        else:
            pool = ProcessPoolExecutor(processes, mp_context=multiprocessing.get_context("spawn"))
            try:
                futures = [pool.submit(_compile_one, m, n, a) for m, n, a, _ in todo]
                for future in as_completed(futures):
                    _done(bar, *future.result(), failed)
            finally:
                pool.shutdown(cancel_futures=True)
    seconds = time.perf_counter() - start
    logger.info("kernels: %d compiled in %.1f s%s", len(todo) - len(failed), seconds,
                f" ({len(failed)} left to compile at first use)" if failed else "")
    notice(f"kernels compiled in {seconds:.0f} s (cached for later runs)")
    return len(todo) - len(failed)


def _done(bar, name: str, seconds: float, error: str | None, failed: list) -> None:
    bar.update()
    bar.set_postfix(last=name.rsplit(".", 1)[-1])
    if error is not None:
        failed.append(name)
        logger.debug("kernels: %s not compiled ahead (%s); it compiles at first use", name, error)
    else:
        logger.debug("kernels: %s compiled in %.1f s", name, seconds)


# ------------------------------------------------------------------------- notice on lazy compiling

_LISTENER = None
_LISTENER_LOCK = threading.Lock()


def install_compile_notice() -> None:
    """Print :data:`NOTICE` (once per process) when a photogram kernel compiles at first use.

    Installed by the executors (in this process and in their workers) and by :func:`warm_kernels`;
    a kernel loaded from the disk cache triggers nothing."""
    global _LISTENER
    with _LISTENER_LOCK:
        if _LISTENER is not None or _jit_disabled():
            return
        from numba.core import event

        class _CompileNotice(event.Listener):
            announced = False

            def on_start(self, ev) -> None:
                if self.announced or getattr(_WARMING, "active", False):
                    return
                dispatcher = (ev.data or {}).get("dispatcher")
                module = getattr(getattr(dispatcher, "py_func", None), "__module__", "") or ""
                if not module.startswith("photogram"):
                    return
                self.announced = True
                from photogram.progress import notice

                name = f"{module.removeprefix('photogram.')}.{dispatcher.py_func.__name__}"
                notice(f"{NOTICE} ({name} and the kernels it calls; a few seconds each, cached for later runs)")

            def on_end(self, ev) -> None:
                pass

        _LISTENER = _CompileNotice()
        event.register("numba:compile", _LISTENER)
