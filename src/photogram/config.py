"""One configuration for the whole pipeline: :class:`PipelineConfig`, saved as ``WORKSPACE/config.yaml``.

:class:`PipelineConfig` is a frozen dataclass made of the stage configurations, each the typed
dataclass its stage takes, with its defaults written once, there:

========================  ===========================================  ==========================
section                   type                                         stage
========================  ===========================================  ==========================
``features``              :class:`FeatureConfig`                  features (+ camera set-up;
                                                                       ``features.thermal``: the
                                                                       detection copy of thermal
                                                                       images)
``matching``              :class:`MatchConfig`                    matching + verification
``mapping``               :class:`MappingConfig`                       mapping (route + mapper)
``thermal``               :class:`ThermalConfig`                       thermal (per-point values)
``georeferencing``        :class:`GeoreferencingConfig`                GPS priors, georeferencing
``dense``                 :class:`DenseStageConfig`                    dense, mesh
``radiance``              :class:`RadianceConfig`                      radiance field
========================  ===========================================  ==========================

plus ``report`` (write ``report.html`` at the end of ``reconstruct``).

It loads from YAML (:func:`load_config`, ``photogram reconstruct ... --config my.yaml``) where only the
keys that differ from the defaults need to be given; command-line options override fields
(:meth:`PipelineConfig.override`, dotted paths such as ``"features.sift.max_image_size"``); an unknown
or mistyped key is a :class:`ConfigError` naming the key and the closest valid one. The resolved
config is saved in the workspace (:func:`save_config`) and printed by ``photogram config WS``; the
stage hashes that decide what to recompute are hashes of the same section objects
(:func:`photogram.pipeline.stage_hash`).

Anchors: OpenSfM's ``config.yaml`` over one config dataclass; COLMAP's per-struct ``Options`` with
``Check()`` (here: a section's ``check()`` method, called when a config is built).
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import os
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from photogram.ba.control_points import ControlPointOptions
from photogram.dense.pipeline import DenseConfig
from photogram.features.harris import HarrisOptions
from photogram.features.pair_matching import MatchConfig
from photogram.features.sift import SiftOptions
from photogram.geo import DEFAULT_GPS_ACCURACY
from photogram.radiance.options import TrainConfig
from photogram.sfm.global_mapper import GlobalMapperOptions
from photogram.sfm.incremental import MapperOptions
from photogram.thermal.preprocess import PreprocessOptions

__all__ = [
    "CONFIG_FILE",
    "ConfigError",
    "DenseStageConfig",
    "FeatureConfig",
    "GeoreferencingConfig",
    "MappingConfig",
    "MatchConfig",
    "PipelineConfig",
    "RadianceConfig",
    "ThermalConfig",
    "config_from_dict",
    "config_to_dict",
    "dump_config",
    "load_config",
    "read_workspace_config",
    "save_config",
]

#: file name of the resolved configuration in a workspace
CONFIG_FILE = "config.yaml"

DETECTORS = ("sift", "harris", "liop")
MAPPERS = ("auto", "incremental", "global")
#: mapping.mapper "auto" takes the global mapper when at least this share of the images carry GPS.
GLOBAL_WHEN_GPS_SHARE = 0.8
INTRINSICS_ROUTES = ("auto", "unknown", "exif")
REFINE_CHOICES = ("auto", "refine", "fixed")


class ConfigError(ValueError):
    """A configuration that cannot be used: an unknown key, a value of the wrong type, a failed check."""


@dataclass(frozen=True)
class FeatureConfig:
    """Feature extraction and camera set-up.

    Attributes:
        sift: detector and descriptor options (``max_image_size`` is the detection size).
        detector: "sift" (DoG + SIFT), "harris" (Harris corners + SIFT descriptors, see ``harris``) or
            "liop" (DoG keypoints + LIOP descriptors, :mod:`photogram.features.liop`; ``sift`` sets the
            detection size and count).
        camera_file: known intrinsics for every image (COLMAP cameras.txt line, OpenCV YAML, K file...).
        camera_model: model of cameras seeded from EXIF when no camera file is given.
        single_camera: one camera for the images of one camera model, EXIF focal length and image size
            (:func:`photogram.pipeline.camera_group_key`; else one per image).
        sensor_width_mm: the sensor width (mm, along the long image side) for the EXIF focal length,
            before the EXIF focal-plane tags and the built-in sensor table (None: those).
        num_workers: extraction processes (0: one per CPU core; 1: in this process).
        thermal: thermal images: detection runs on the 8-bit image these options make
            (:func:`photogram.thermal.preprocess.preprocess_for_detection`; the files are never changed),
            nearly uniform images are skipped with a warning, and mixed bit depths are an error. None: off.
    """

    sift: SiftOptions = field(default_factory=SiftOptions)
    detector: str = "sift"
    harris: HarrisOptions = field(default_factory=HarrisOptions)
    camera_file: str | None = None
    camera_model: str = "SIMPLE_RADIAL"
    single_camera: bool = True
    sensor_width_mm: float | None = None
    num_workers: int = 0
    thermal: PreprocessOptions | None = None

    def check(self) -> None:
        if self.sensor_width_mm is not None and not self.sensor_width_mm > 0:
            raise ConfigError(f"features.sensor_width_mm must be positive, got {self.sensor_width_mm}")
        if self.detector not in DETECTORS:
            raise ConfigError(f"unknown detector {self.detector!r} (features.detector); use 'sift', 'harris' or "
                              "'liop'")


@dataclass(frozen=True)
class MappingConfig:
    """The mapping stage.

    Attributes:
        intrinsics: "auto" (by what the images carry), "unknown" (projective reconstruction,
            auto-calibration, self-calibrating BA) or "exif" (EXIF or default focal prior, refined by BA);
            a camera file makes the route "known" (:func:`photogram.sfm.projective.choose_intrinsics_route`).
        refine_intrinsics: "auto" (focal length and distortion refined by bundle adjustment, unless a
            camera file gave them), "refine" (refined, also a known camera's) or "fixed" (kept); it sets
            ``options.refine_focal`` and ``options.refine_extra`` (see :meth:`mapper_options`).
        options: the mapper's options (the incremental mapper's, and the adjustment, triangulation and
            filtering settings the global mapper shares).
        mapper: "incremental" (one image at a time, COLMAP's), "global" (all rotations, then all
            positions, then one adjustment: :func:`photogram.sfm.global_mapper.global_mapping`, GLOMAP's) or
            "auto": global for a survey whose images carry GPS (at least :data:`GLOBAL_WHEN_GPS_SHARE` of
            them, GPS priors on), where positioning is anchored by the fixes and one chain of weakly linked
            images does not split the model; incremental otherwise (:func:`photogram.pipeline.resolve_mapper`).
        global_mapper: the global mapper's own options.
    """

    intrinsics: str = "auto"
    refine_intrinsics: str = "auto"
    options: MapperOptions = field(default_factory=MapperOptions)
    mapper: str = "auto"
    global_mapper: GlobalMapperOptions = field(default_factory=GlobalMapperOptions)

    def check(self) -> None:
        if self.intrinsics not in INTRINSICS_ROUTES:
            raise ConfigError(f"mapping.intrinsics: {self.intrinsics!r} is not one of {', '.join(INTRINSICS_ROUTES)}")
        if self.refine_intrinsics not in REFINE_CHOICES:
            raise ConfigError(f"mapping.refine_intrinsics: {self.refine_intrinsics!r} is not one of "
                              f"{', '.join(REFINE_CHOICES)}")
        if self.mapper not in MAPPERS:
            raise ConfigError(f"mapping.mapper: {self.mapper!r} is not one of {', '.join(MAPPERS)}")
        if self.options.flat_nadir_focal not in ("prior", "fixed", "refine"):
            raise ConfigError(f"mapping.options.flat_nadir_focal: {self.options.flat_nadir_focal!r} is not one of "
                              "prior, fixed, refine")
        if not self.options.flat_nadir_focal_sigma > 0:
            raise ConfigError(f"mapping.options.flat_nadir_focal_sigma must be positive, got "
                              f"{self.options.flat_nadir_focal_sigma}")
        if self.options.max_reproj_error_px <= 0:
            raise ConfigError(f"mapping.options.max_reproj_error_px must be positive, got "
                              f"{self.options.max_reproj_error_px}")


@dataclass(frozen=True)
class ThermalConfig:
    """The thermal stage (per-point temperatures and the consistency report). It runs when
    ``features.thermal`` (the detection preprocessing of thermal images) is set.

    Attributes:
        linear: (gain, offset): raw counts to degrees Celsius, T = gain * counts + offset; None: the raw
            values are kept (unit "counts").
    """

    linear: tuple[float, float] | None = None


@dataclass(frozen=True)
class GeoreferencingConfig:
    """EXIF GPS positions as pose priors, ground control points, and the georeferencing of the models.

    Attributes:
        gps_accuracy: standard deviation of the GPS positions, metres (east, north, up).
        gps_priors: adjust with the priors (False: the models are still georegistered by a Sim3).
        gcp_file: ground control points (OpenDroneMap ``gcp_list.txt`` or a Metashape markers XML): after
            mapping, the models are brought into their frame and adjusted with them
            (:func:`photogram.ba.control_points.adjust_with_control_points`); with GPS too, the control
            points' frame wins (the GPS priors serve the mapping only). None: no control points.
        control_points: how they enter the adjustment (weights, check points, leave-one-out).
    """

    gps_accuracy: tuple[float, float, float] = DEFAULT_GPS_ACCURACY

    gps_priors: bool = True
    gcp_file: str | None = None
    control_points: ControlPointOptions = field(default_factory=ControlPointOptions)

    def check(self) -> None:
        if not all(s > 0 for s in self.gps_accuracy):
            raise ConfigError(f"georeferencing.gps_accuracy must be positive, got {list(self.gps_accuracy)}")


@dataclass(frozen=True)
class DenseStageConfig:
    """The dense stage of ``reconstruct`` (depth maps, fused points, mesh of one model).

    Attributes:
        enabled: run it after mapping (``reconstruct --dense``; ``photogram dense`` always runs it).
        model: the sparse model it densifies.
        options: the dense pipeline's options (:class:`photogram.dense.pipeline.DenseConfig`).
    """

    enabled: bool = False
    model: int = 0
    options: DenseConfig = field(default_factory=DenseConfig)


@dataclass(frozen=True)
class RadianceConfig:
    """The radiance stage (a radiance field trained on the largest model, ``photogram radiance train``).

    Attributes:
        enabled: train it at the end of ``reconstruct`` (needs the ``radiance`` extra: torch).
        model: the sparse model trained on (None: the one with most images).
        max_size: longest image side for training, pixels.
        frames, eval_frames: training and held-out frames ("r_0,r_1" or "r_0..r_19"; None: all, none).
        temperature_dir: per-pixel temperature images (same stems as the images) for a temperature channel.
        train: the trainer's options (:class:`photogram.radiance.options.TrainConfig`).
    """

    enabled: bool = False
    model: int | None = None
    max_size: int = 400
    frames: str | None = None
    eval_frames: str | None = None
    temperature_dir: str | None = None
    train: TrainConfig = field(default_factory=TrainConfig)

    def check(self) -> None:
        if self.max_size < 8:
            raise ConfigError(f"radiance.max_size must be at least 8, got {self.max_size}")


@dataclass(frozen=True)
class PipelineConfig:
    """Every setting of ``photogram reconstruct``, one frozen object (see the module docstring).

    Attributes:
        features, matching, mapping, thermal, georeferencing, dense, radiance: the stage sections.
        report: write ``report.html`` at the end of ``reconstruct``.
    """

    features: FeatureConfig = field(default_factory=FeatureConfig)
    matching: MatchConfig = field(default_factory=MatchConfig)
    mapping: MappingConfig = field(default_factory=MappingConfig)
    thermal: ThermalConfig = field(default_factory=ThermalConfig)
    georeferencing: GeoreferencingConfig = field(default_factory=GeoreferencingConfig)
    dense: DenseStageConfig = field(default_factory=DenseStageConfig)
    radiance: RadianceConfig = field(default_factory=RadianceConfig)
    report: bool = True

    def check(self) -> None:
        from photogram.features.pairs import parse_pair_spec

        if self.matching.pairs != "file":
            try:
                parse_pair_spec(self.matching.pairs)
            except ValueError as err:
                raise ConfigError(f"matching.pairs: {err}") from None
        elif not self.matching.pairs_file:
            raise ConfigError("matching.pairs is 'file' but matching.pairs_file is not set")

    def override(self, updates: Mapping[str, Any]) -> PipelineConfig:
        """A copy with the fields at the dotted paths of ``updates`` replaced (e.g.
        ``{"features.sift.max_image_size": 800}``), checked like a loaded config. A path into a section
        that is None (``features.thermal``) starts that section from its type's defaults."""
        nested: dict = {}
        for path, value in updates.items():
            keys = path.split(".")
            node = nested
            for key in keys[:-1]:
                node = node.setdefault(key, {})
                if not isinstance(node, dict):
                    raise ConfigError(f"{path}: {'.'.join(keys[:-1])} is given a value and fields at once")
            node[keys[-1]] = value
        return config_from_dict(nested, base=self)

    def mapper_options(self) -> MapperOptions:
        """The mapper's options with ``mapping.refine_intrinsics`` applied: "fixed", or "auto" with a camera
        file, keeps the intrinsics (``refine_focal`` and ``refine_extra`` False); "refine" refines them."""
        options = self.mapping.options
        choice = self.mapping.refine_intrinsics
        if choice == "refine":
            return dataclasses.replace(options, refine_focal=True, refine_extra=True)
        if choice == "fixed" or (choice == "auto" and self.known_camera):
            return dataclasses.replace(options, refine_focal=False, refine_extra=False)
        return options

    @property
    def known_camera(self) -> bool:
        return self.features.camera_file is not None

    @property
    def thermal_enabled(self) -> bool:
        return self.features.thermal is not None


# ----------------------------------------------------------------------------------------- to / from dict


def config_to_dict(obj: Any) -> Any:
    """A config (or any value inside one) as plain YAML/JSON data: dataclasses as dicts in field order,
    tuples as lists, enums by name."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: config_to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, enum.Enum):
        return obj.name
    if isinstance(obj, (list, tuple)):
        return [config_to_dict(v) for v in obj]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def config_from_dict(data: Mapping[str, Any] | None, base: Any = None, cls: type | None = None,
                     where: str = "") -> Any:
    """A config dataclass built from ``data`` over ``base`` (default: ``cls()``, itself default
    :class:`PipelineConfig`): every key of ``data`` must be a field (else :class:`ConfigError` naming
    the key, with the closest field as a suggestion), every value must have the field's type (ints are
    accepted for floats, lists for tuples, enum names for enums, None only where the type allows it);
    keys not given keep ``base``'s values, so a file needs only what differs from the defaults. Each
    built section's ``check()`` runs."""
    if base is None:
        base = (cls or PipelineConfig)()
    cls = type(base)
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where.rstrip('.') or 'the configuration'}: expected a mapping of keys to values, got "
                          f"{type(data).__name__} {data!r}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    hints = typing.get_type_hints(cls)
    changes = {}
    for key, value in data.items():
        path = f"{where}{key}"
        if key not in fields:
            close = difflib.get_close_matches(str(key), list(fields), n=1, cutoff=0.5)
            hint = f"; did you mean '{where}{close[0]}'?" if close else f"; valid keys here: {', '.join(fields)}"
            raise ConfigError(f"unknown key '{path}'{hint}")
        changes[key] = _coerce(value, hints[key], getattr(base, key), path)
    try:
        out = dataclasses.replace(base, **changes) if changes else base
    except (TypeError, ValueError) as err:  # a section's own __post_init__ check
        raise ConfigError(f"{where.rstrip('.') or 'configuration'}: {err}") from None
    check = getattr(out, "check", None)
    if callable(check):
        try:
            check()
        except ConfigError:
            raise
        except ValueError as err:
            raise ConfigError(str(err)) from None
    return out


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", None) or str(tp).replace("typing.", "")


def _coerce(value: Any, tp: Any, current: Any, path: str) -> Any:
    """``value`` as type ``tp`` (the field's annotation), over the field's ``current`` value."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            if len(options) < len(typing.get_args(tp)):
                return None
            raise ConfigError(f"{path}: a value is required (null is not allowed)")
        errors = []
        for option in options:
            try:
                return _coerce(value, option, current if _is_instance(current, option) else None, path)
            except ConfigError as err:
                errors.append(str(err))
        raise ConfigError(errors[0] if len(errors) == 1 else f"{path}: {value!r} is none of "
                          f"{', '.join(_type_name(o) for o in options)}")
    if dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        return config_from_dict(value, base=current if isinstance(current, tp) else tp(), where=f"{path}.")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{path}: expected a list, got {type(value).__name__} {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], None, f"{path}[{k}]") for k, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(f"{path}: expected a list of {len(args)} values, got {len(value)}")
        return tuple(_coerce(v, a, None, f"{path}[{k}]") for k, (v, a) in enumerate(zip(value, args, strict=True)))
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        if isinstance(value, tp):
            return value
        if isinstance(value, str) and value in tp.__members__:
            return tp[value]
        raise ConfigError(f"{path}: {value!r} is not one of {', '.join(tp.__members__)}")
    if tp is bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(f"{path}: expected true or false, got {value!r}")
    if tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ConfigError(f"{path}: expected an integer, got {value!r}")
    if tp is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise ConfigError(f"{path}: expected a number, got {value!r}")
    if tp is str:
        if isinstance(value, str):
            return value
        if isinstance(value, os.PathLike):
            return os.fspath(value)
        raise ConfigError(f"{path}: expected a string, got {value!r}")
    if tp is Any:
        return value
    raise ConfigError(f"{path}: cannot read a value of type {_type_name(tp)}")


def _is_instance(value: Any, tp: Any) -> bool:
    return isinstance(tp, type) and isinstance(value, tp)


# ----------------------------------------------------------------------------------------- YAML files


def dump_config(config: PipelineConfig) -> str:
    """The YAML text of a config (every field, in field order)."""
    import yaml

    header = ("# photogram configuration: every setting of the run. Load it with\n"
              "#   photogram reconstruct IMAGES -o WORKSPACE --config THIS_FILE\n"
              "# (a file needs only the keys that differ from the defaults; options on the command line win)\n")
    return header + yaml.safe_dump(config_to_dict(config), sort_keys=False, default_flow_style=False, width=100)


def load_config(path: str | os.PathLike, base: PipelineConfig | None = None) -> PipelineConfig:
    """A :class:`PipelineConfig` from a YAML file (keys not given keep ``base``'s values, default the
    defaults). Raises :class:`ConfigError` naming the file on a malformed file, an unknown key or a wrong type."""
    import yaml

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such configuration file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path}: cannot read the configuration: {err}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: not valid YAML: {err}") from None
    try:
        return config_from_dict(data, base=base or PipelineConfig())
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None


def save_config(workspace_root: str | os.PathLike, config: PipelineConfig) -> Path:
    """Write the resolved config to ``WORKSPACE/config.yaml`` (atomically); returns the path."""
    from photogram.io.atomic import atomic_write_text

    path = Path(workspace_root) / CONFIG_FILE
    atomic_write_text(path, dump_config(config))
    return path


def read_workspace_config(workspace_root: str | os.PathLike) -> PipelineConfig | None:
    """The config saved in a workspace (None when it has none)."""
    path = Path(workspace_root) / CONFIG_FILE
    return load_config(path) if path.is_file() else None
