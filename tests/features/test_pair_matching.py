"""The matching stage's worker module stays light: a spawn worker imports it before its first pair."""

from __future__ import annotations

import pickle
import subprocess
import sys

from photogram.config import MatchConfig as ConfigMatchConfig
from photogram.features.pair_matching import MatchConfig


def test_the_worker_module_does_not_import_the_pipeline() -> None:
    code = ("import sys, photogram.features.pair_matching as m; "
            "heavy = [n for n in ('photogram.config', 'photogram.pipeline', 'photogram.ba', 'photogram.sfm', "
            "'photogram.dense', 'photogram.radiance', 'cv2') if n in sys.modules]; print(heavy)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]", f"the matching worker imports {run.stdout.strip()}"


def test_the_config_module_gives_the_same_match_config() -> None:
    assert ConfigMatchConfig is MatchConfig
    config = MatchConfig(guided=True, seed=3)
    assert pickle.loads(pickle.dumps(config)) == config
    assert type(pickle.loads(pickle.dumps(config))).__module__ == "photogram.features.pair_matching"
