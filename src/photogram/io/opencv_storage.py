"""OpenCV FileStorage files (YAML ``%YAML:1.0`` and XML ``<opencv_storage>``) read in pure Python.

``cv2.FileStorage`` corrupts the heap on some malformed YAML (found by the parser fuzzing of issue 13:
"malloc(): invalid size", then the process dies), so files from users never reach it. This reader
covers what calibration files hold: scalars, strings, sequences, nested maps and ``opencv-matrix``
nodes (``rows``, ``cols``, ``dt``, ``data``), returned as numpy arrays.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import yaml


class _Loader(yaml.SafeLoader):
    """SafeLoader that knows OpenCV's matrix tags."""


def _matrix(loader: yaml.SafeLoader, node: yaml.Node) -> np.ndarray:
    fields = loader.construct_mapping(node, deep=True)
    return _matrix_from_fields(fields, f"line {node.start_mark.line + 1}")


def _matrix_from_fields(fields: Any, where: str) -> np.ndarray:
    if isinstance(fields, dict) and "sizes" in fields and "data" in fields:  # opencv-nd-matrix
        sizes = fields["sizes"] if isinstance(fields["sizes"], list) else [fields["sizes"]]
        if not (sizes and all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in sizes)):
            raise ValueError(f"{where}: an opencv-nd-matrix needs a list of sizes")
        fields = {**fields, "rows": sizes[0], "cols": int(np.prod(sizes[1:])) if len(sizes) > 1 else 1}
    if not isinstance(fields, dict) or not {"rows", "cols", "data"} <= set(fields):
        raise ValueError(f"{where}: an opencv-matrix needs rows, cols and data")
    rows, cols, data = fields["rows"], fields["cols"], fields["data"]
    if data is None:
        data = []
    if isinstance(data, (int, float)):
        data = [data]
    if not (isinstance(rows, int) and isinstance(cols, int) and not isinstance(rows, bool) and rows >= 0 and cols >= 0
            and isinstance(data, list) and all(isinstance(v, (int, float)) for v in data)):
        raise ValueError(f"{where}: an opencv-matrix needs integer rows and cols and a list of numbers")
    channels = 1
    match = re.fullmatch(r"(\d*)[a-zA-Z]", str(fields.get("dt", "d")).strip())
    if match and match.group(1):
        channels = int(match.group(1))
    if len(data) != rows * cols * channels:
        raise ValueError(f"{where}: an opencv-matrix of {rows}x{cols}x{channels} needs {rows * cols * channels} "
                         f"values, has {len(data)}")
    values = np.asarray(data, dtype=np.float64)
    return values.reshape(rows, cols, channels) if channels > 1 else values.reshape(rows, cols)


for _tag in ("tag:yaml.org,2002:opencv-matrix", "!opencv-matrix", "tag:yaml.org,2002:opencv-nd-matrix"):
    _Loader.add_constructor(_tag, _matrix)


def _parse_yaml(text: str, path: Path) -> dict[str, Any]:
    # OpenCV writes "%YAML:1.0", which is not a valid YAML directive; drop the directive line
    body = re.sub(r"\A\s*%YAML[: ]\s*\d+\.\d+[^\n]*\n", "", text)
    try:
        doc = yaml.load(body, Loader=_Loader)  # a SafeLoader subclass: only the matrix tags are added
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1 + (text != body)}, column {mark.column + 1}" if mark else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ValueError(f"{path}: not a valid OpenCV FileStorage file (YAML{where}): {problem}") from None
    except ValueError as err:
        raise ValueError(f"{path}: {err}") from None
    except RecursionError:
        raise ValueError(f"{path}: not a valid OpenCV YAML file: nested too deeply") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: an OpenCV YAML file must hold a map of named values at the top level")
    return doc


def _xml_value(node: ET.Element, where: str) -> Any:
    if node.get("type_id") in ("opencv-matrix", "opencv-nd-matrix"):
        fields = {child.tag: _xml_value(child, where) for child in node}
        data = fields.get("data")
        fields["data"] = data if isinstance(data, list) else [data] if data is not None else None
        return _matrix_from_fields(fields, f"{where}: <{node.tag}>")
    children = list(node)
    if children:
        return {child.tag: _xml_value(child, where) for child in children}
    words = (node.text or "").split()
    numbers = []
    for word in words:
        try:
            numbers.append(int(word) if re.fullmatch(r"[+-]?\d+", word) else float(word))
        except ValueError:
            return " ".join(words).strip('"')
    return numbers[0] if len(numbers) == 1 else numbers


def _parse_xml(text: str, path: Path) -> dict[str, Any]:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        line, column = err.position
        raise ValueError(f"{path}: not a valid OpenCV FileStorage file (XML at line {line}, "
                         f"column {column + 1})") from None
    if root.tag != "opencv_storage":
        raise ValueError(f"{path}: the XML root is <{root.tag}>, not <opencv_storage>")
    try:
        return {child.tag: _xml_value(child, str(path)) for child in root}
    except RecursionError:
        raise ValueError(f"{path}: not a valid OpenCV XML file: nested too deeply") from None


def read_opencv_storage(path: str | os.PathLike, text: str | None = None) -> dict[str, Any]:
    """The top-level named values of an OpenCV FileStorage YAML or XML file.

    Args:
        path: the file (named in errors).
        text: its content when already read (else read as UTF-8).
    Returns:
        {name: value}; values are numbers, strings, lists, dicts, or float64 arrays for opencv-matrix
        nodes ((rows, cols), or (rows, cols, channels)).
    Raises:
        ValueError: naming the file (and line when known): not YAML/XML, no top-level map, a malformed
            opencv-matrix.
    """
    path = Path(path)
    if text is None:
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as err:
            raise ValueError(f"{path}: not a text file (byte {err.start} is not UTF-8)") from None
    stripped = text.lstrip("\ufeff \t\r\n")
    if stripped.startswith("<"):
        return _parse_xml(stripped, path)
    return _parse_yaml(text, path)


def storage_numbers(value: Any) -> np.ndarray | None:
    """A FileStorage value as a float64 array (a matrix, a list of numbers, or one number), else None."""
    if isinstance(value, np.ndarray):
        return value.astype(np.float64)
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return np.array([float(value)])
    if isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return np.array(value, dtype=np.float64)
    return None
