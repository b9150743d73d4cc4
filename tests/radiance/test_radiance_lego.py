"""Real data: the radiance field of nerf-synthetic lego (train r_0..r_19, held-out r_20..r_24, 200x200).

A step budget, not a time budget, so the figure does not depend on the machine's load; the 10-minute
figure (PSNR >= 24 dB) is benchmarks/radiance.py's.
"""

from __future__ import annotations

import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")

from photogram.datasets.strecha import shared_data_dir
from photogram.radiance.dataset import load_transforms_views, parse_names
from photogram.radiance.train import TrainConfig, Trainer

LEGO = shared_data_dir() / "nerf-synthetic-lego-subset" / "lego"


@pytest.mark.slow
def test_lego_novel_views_after_a_short_training() -> None:
    transforms = LEGO / "transforms_train.json"
    if not transforms.is_file():
        pytest.skip(f"real dataset nerf-synthetic-lego-subset not found under {shared_data_dir()} (set PHOTOGRAM_DATA)")
    train = load_transforms_views(transforms, parse_names("r_0..r_19"), 200)
    test = load_transforms_views(transforms, parse_names("r_20..r_24"), 200)
    trainer = Trainer(train, TrainConfig(max_steps=200, seed=0), test)
    result = trainer.run()
    ev = trainer.evaluate()
    print(f"lego, {result.steps} steps, {result.train_seconds:.0f} s: held-out PSNR {ev['psnr']:.2f} dB, "
          f"SSIM {ev['ssim']:.4f}")
    assert ev["psnr"] >= 20.0  # a blank white image scores ~11 dB, the mean colour ~12 dB
    assert ev["ssim"] >= 0.70
    assert all(m["psnr"] >= 18.0 for m in ev["per_view"].values()), ev["per_view"]
