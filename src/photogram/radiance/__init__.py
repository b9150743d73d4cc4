"""Radiance fields: novel views from a reconstruction, trained on the CPU in minutes.

Owns novel-view synthesis from a reconstruction: rays of photogram cameras, the fields, the renderer,
the trainer and the image metrics, and the one OpenGL ↔ OpenCV camera converter of the project. It
builds on camera, geometry and io; the ``radiance`` command drives it.

A radiance field maps a 3D position x and a viewing direction d to a volume density σ(x) and a colour
c(x, d); a pixel is rendered by integrating along its ray, C = Σᵢ Tᵢ (1 − exp(−σᵢ δᵢ)) cᵢ with
Tᵢ = exp(−Σ_{j<i} σⱼ δⱼ) (Mildenhall et al., "NeRF: Representing Scenes as Neural Radiance Fields for
View Synthesis", ECCV 2020). Modules:

- :mod:`.rays`: rays of photogram cameras (any COLMAP model, OpenCV axes) and of nerfstudio/Blender
  ``transforms.json`` files (through the one OpenGL↔OpenCV converter), scene bounds, RGBA compositing.
  NumPy only: importable without torch.
- :mod:`.dataset`: posed training / test views from a workspace model or a ``transforms.json``.
- :mod:`.encoding`: the positional encoding γ(p).
- :mod:`.fields`: the fast default (a dense voxel grid of density and spherical-harmonic colour,
  trilinear, coarse to fine, in the spirit of Plenoxels / DVGO) and the classic NeRF MLP.
- :mod:`.sampling`: ray–box clipping, stratified samples with jitter, the occupancy grid.
- :mod:`.render`: volume rendering (transmittance, weights, colour, depth, opacity).
- :mod:`.metrics`: PSNR and SSIM (Wang et al. 2004).
- :mod:`.train`: the trainer (Adam, learning-rate schedule, progress bar, checkpoints, time budget).

Everything but :mod:`.rays` needs the optional extra ``photogram[radiance]`` (torch); importing those
modules without it raises an ImportError that says how to install it.
"""

from __future__ import annotations

TORCH_HINT = "the radiance field needs torch: pip install 'photogram[radiance]' (torch==2.13.0, CPU build)"


def require_torch():
    """Import torch or raise an ImportError naming the extra to install."""
    try:
        import torch
    except ImportError as exc:  # pragma: no cover - exercised only without torch
        raise ImportError(TORCH_HINT) from exc
    return torch
