"""The reconstruct command's options reach the stage configurations."""

from __future__ import annotations

from photogram.cli import build_parser
from photogram.commands.pipeline_options import config_from_args
from photogram.sfm.incremental import MapperOptions


def _mapper(*options: str) -> MapperOptions:
    args = build_parser().parse_args(["reconstruct", "IMAGES", "-o", "WS", *options])
    return config_from_args(args).mapper_options()


def test_mapper_defaults_and_switches() -> None:
    default = _mapper()
    assert default.max_reproj_error_px == MapperOptions.max_reproj_error_px
    assert default.refine_focal and not default.refine_principal_point
    known = _mapper("--camera", "cam.txt")
    assert not known.refine_focal and not known.refine_extra
    tuned = _mapper("--camera", "cam.txt", "--refine-intrinsics", "--refine-principal-point",
                    "--max-reproj-error", "1.5", "--seed", "3")
    assert tuned.refine_focal and tuned.refine_extra and tuned.refine_principal_point
    assert tuned.max_reproj_error_px == 1.5 and tuned.seed == 3
