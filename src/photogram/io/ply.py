"""PLY point clouds and meshes: binary little-endian and ASCII, written atomically.

:func:`write_ply` writes one ``vertex`` element with the properties, in this order,
``x y z`` (``double`` by default, lossless; ``coord_dtype=np.float32`` gives COLMAP's ``float``),
``nx ny nz`` (same type as the coordinates), ``red green blue [alpha]`` (``uchar``), then the ``extra``
scalar properties in the order given (e.g. ``float temperature``), and optionally a ``face`` element
``property list uchar int vertex_indices``. The header has no comment unless ``comments`` are given, so
it is exactly predictable, e.g.::

    ply
    format binary_little_endian 1.0
    element vertex 2
    property double x
    property double y
    property double z
    property uchar red
    property uchar green
    property uchar blue
    property float temperature
    end_header

and a binary file is ``len(header) + N * record_size (+ F * (1 + 4 k))`` bytes. :func:`read_ply` reads
those files back (and any PLY with scalar vertex properties, binary little/big-endian or ASCII, and
list properties of constant length such as triangle faces). pycolmap's ``Reconstruction.import_PLY``
reads what :func:`write_ply` writes as long as every property is ``float``, ``double`` or ``uchar``
(COLMAP's PLY reader refuses other types, e.g. a ``ushort`` extra, and ignores faces).
"""

from __future__ import annotations

import io
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from photogram.io.atomic import atomic_writer

__all__ = ["read_ply", "write_ply"]

# PLY type name -> numpy type (both spellings of the specification are read; the first is written).
_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}
_NAME_OF_TYPE = {"i1": "char", "u1": "uchar", "i2": "short", "u2": "ushort", "i4": "int", "u4": "uint",
                 "f4": "float", "f8": "double"}
_ASCII_FMT = {"f4": "%.9g", "f8": "%.17g"}  # enough digits to read back the same value; ints use %d
_RESERVED = {"x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "alpha",
             "points", "normals", "colors", "faces"}
_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}


# ============================================================================================ writing


def write_ply(path: str | os.PathLike, points: np.ndarray, colors: np.ndarray | None = None,
              normals: np.ndarray | None = None, extra: Mapping[str, np.ndarray] | None = None,
              binary: bool = True, *, faces: np.ndarray | None = None, coord_dtype: type = np.float64,
              comments: Iterable[str] = ()) -> None:
    """Write a point cloud (or a mesh with ``faces``) as PLY, atomically (temporary file, then rename).

    Args:
        path: destination file; its folder must exist.
        points: (N, 3) finite vertex positions.
        colors: (N, 3) RGB or (N, 4) RGBA, integers in 0..255 (any integer dtype), or None.
        normals: (N, 3) or None.
        extra: more per-vertex scalar properties, name -> (N,) array, written in the given order with
            their own type (float32 -> ``float``, float64 -> ``double``, uint8 -> ``uchar``, int32 ->
            ``int``, ...; bool -> ``uchar``, float16 -> ``float``, 64-bit integers -> ``int``/``uint``
            when the values fit). Names are identifiers other than the built-in ones (x, nx, red, ...).
        binary: binary little-endian (default) or ASCII.
        faces: (F, k) vertex indices (k >= 3, e.g. triangles), written as
            ``property list uchar int vertex_indices``; or None.
        coord_dtype: np.float64 (``double``, default) or np.float32 (``float``) for x y z and nx ny nz.
        comments: header comment lines (without the ``comment`` keyword), none by default.
    Raises:
        ValueError: wrong shapes, non-finite points, colors outside 0..255, bad property names or
            types, face indices out of range.
        OSError: the file cannot be written (an existing file is left untouched).
    """
    path = Path(path)
    pts = np.asarray(points)
    if pts.ndim != 2 or pts.shape[1] != 3 or not np.issubdtype(pts.dtype, np.number):
        raise ValueError(f"write_ply({path}): points must be a numeric (N, 3) array, got shape {pts.shape}")
    n = len(pts)
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"write_ply({path}): points must be finite")
    cdt = np.dtype(coord_dtype)
    if cdt not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise ValueError(f"write_ply({path}): coord_dtype must be float32 or float64, got {cdt}")
    columns: list[tuple[str, np.ndarray]] = [(axis, pts[:, k].astype(cdt)) for k, axis in enumerate("xyz")]
    if normals is not None:
        nrm = np.asarray(normals)
        if nrm.shape != (n, 3):
            raise ValueError(f"write_ply({path}): normals must have shape ({n}, 3), got {nrm.shape}")
        columns += [(name, nrm[:, k].astype(cdt)) for k, name in enumerate(("nx", "ny", "nz"))]
    if colors is not None:
        columns += _color_columns(path, colors, n)
    for name, values in (extra or {}).items():
        columns.append((name, _extra_column(path, name, values, n)))
    face_array = None if faces is None else _check_faces(path, faces, n)

    lines = ["ply", f"format {'binary_little_endian' if binary else 'ascii'} 1.0"]
    for comment in comments:
        if "\n" in comment or "\r" in comment:
            raise ValueError(f"write_ply({path}): a comment must be one line, got {comment!r}")
        lines.append(f"comment {comment}".rstrip())
    lines.append(f"element vertex {n}")
    lines += [f"property {_NAME_OF_TYPE[col.dtype.str[1:]]} {name}" for name, col in columns]
    if face_array is not None:
        lines += [f"element face {len(face_array)}", "property list uchar int vertex_indices"]
    lines.append("end_header")
    header = ("\n".join(lines) + "\n").encode("ascii")

    endian = "<" if binary else "="
    table = np.empty(n, dtype=np.dtype([(name, endian + col.dtype.str[1:]) for name, col in columns]))
    for name, col in columns:
        table[name] = col
    if binary:
        body = [table.tobytes()]
        if face_array is not None:
            k = face_array.shape[1]
            face_table = np.empty(len(face_array), dtype=np.dtype([("n", "u1"), ("v", "<i4", (k,))]))
            face_table["n"] = k
            face_table["v"] = face_array
            body.append(face_table.tobytes())
    else:
        text = io.StringIO()
        if n:
            np.savetxt(text, table, fmt=[_ASCII_FMT.get(col.dtype.str[1:], "%d") for _, col in columns])
        if face_array is not None and len(face_array):
            counts = np.full((len(face_array), 1), face_array.shape[1], dtype=np.int64)
            np.savetxt(text, np.hstack([counts, face_array]), fmt="%d")
        body = [text.getvalue().encode("ascii")]
    _atomic_write(path, [header, *body])


def _color_columns(path: Path, colors: np.ndarray, n: int) -> list[tuple[str, np.ndarray]]:
    col = np.asarray(colors)
    if col.ndim != 2 or col.shape[0] != n or col.shape[1] not in (3, 4):
        raise ValueError(f"write_ply({path}): colors must have shape ({n}, 3) or ({n}, 4), got {col.shape}")
    if not (np.issubdtype(col.dtype, np.integer) or col.dtype == np.bool_):
        raise ValueError(f"write_ply({path}): colors must be integers in 0..255 (e.g. uint8), got {col.dtype}")
    if col.size and (col.min() < 0 or col.max() > 255):
        raise ValueError(f"write_ply({path}): colors must be in 0..255")
    names = ("red", "green", "blue", "alpha")
    return [(names[k], col[:, k].astype(np.uint8)) for k in range(col.shape[1])]


def _extra_column(path: Path, name: str, values: np.ndarray, n: int) -> np.ndarray:
    if not isinstance(name, str) or not _NAME_RE.match(name) or name in _RESERVED:
        raise ValueError(f"write_ply({path}): bad extra property name {name!r} (an identifier, not one of "
                         f"{sorted(_RESERVED)})")
    arr = np.asarray(values)
    if arr.shape != (n,):
        raise ValueError(f"write_ply({path}): extra property {name!r} must have shape ({n},), got {arr.shape}")
    if arr.dtype == np.bool_:
        return arr.astype(np.uint8)
    if arr.dtype == np.float16:
        return arr.astype(np.float32)
    if arr.dtype.kind in "iu" and arr.dtype.itemsize == 8:
        for target in (np.int32, np.uint32):
            info = np.iinfo(target)
            if not arr.size or (arr.min() >= info.min and arr.max() <= info.max):
                return arr.astype(target)
        raise ValueError(f"write_ply({path}): extra property {name!r} has 64-bit integers beyond 32 bits "
                         "(PLY has no 64-bit integer type)")
    if arr.dtype.kind not in "iuf" or arr.dtype.str[1:] not in _NAME_OF_TYPE:
        raise ValueError(f"write_ply({path}): extra property {name!r} has unsupported type {arr.dtype}")
    return arr.astype(arr.dtype.newbyteorder("="))


def _check_faces(path: Path, faces: np.ndarray, n: int) -> np.ndarray:
    f = np.asarray(faces)
    if f.ndim != 2 or not 3 <= f.shape[1] <= 255 or not np.issubdtype(f.dtype, np.integer):
        raise ValueError(f"write_ply({path}): faces must be an integer (F, k) array with 3 <= k <= 255, "
                         f"got {f.dtype} {f.shape}")
    if f.size and (f.min() < 0 or f.max() >= n):
        raise ValueError(f"write_ply({path}): face vertex indices must be in 0..{n - 1}")
    return f.astype(np.int32)


def _atomic_write(path: Path, chunks: list[bytes]) -> None:
    with atomic_writer(path, "wb") as handle:
        for chunk in chunks:
            handle.write(chunk)


# ============================================================================================ reading


class _Element:
    def __init__(self, name: str, count: int) -> None:
        self.name = name
        self.count = count
        # (name, numpy type code, list count type code or None)
        self.properties: list[tuple[str, str, str | None]] = []


def _parse_header(path: Path, data: bytes) -> tuple[str | None, list[_Element], int]:
    """(byte order or None for ASCII, elements, offset of the body)."""
    marker = re.search(rb"(?m)^end_header[ \t]*\r?\n", data)
    if not data.startswith(b"ply") or marker is None:
        raise ValueError(f"{path}: not a PLY file (no 'ply' magic or no 'end_header' line)")
    try:
        text = data[:marker.start()].decode("ascii")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: the PLY header is not ASCII") from None
    body_size = len(data) - marker.end()
    lines = text.replace("\r", "").split("\n")
    if lines[0].strip() != "ply":
        raise ValueError(f"{path}: header line 1: expected 'ply', got {lines[0]!r}")
    order: str | None = None
    seen_format = False
    elements: list[_Element] = []
    for k, line in enumerate(lines[1:], start=2):
        tokens = line.split()
        if not tokens or tokens[0] in ("comment", "obj_info"):
            continue
        try:
            if tokens[0] == "format":
                if len(tokens) != 3 or tokens[1] not in _FORMATS:
                    raise ValueError(f"unknown format {' '.join(tokens[1:])!r}")
                order, seen_format = _FORMATS[tokens[1]], True
            elif tokens[0] == "element":
                if len(tokens) != 3:
                    raise ValueError("expected 'element NAME COUNT'")
                count = int(tokens[2])
                if count < 0:
                    raise ValueError(f"negative element count {count}")
                if count > body_size:  # every record takes at least one byte (binary) or token (ASCII)
                    raise ValueError(f"element count {count} is larger than the {body_size} bytes of data "
                                     "after the header")
                elements.append(_Element(tokens[1], count))
            elif tokens[0] == "property":
                if not elements:
                    raise ValueError("a property before any element")
                if len(tokens) == 3:
                    elements[-1].properties.append((tokens[2], _PLY_TYPES[tokens[1]], None))
                elif len(tokens) == 5 and tokens[1] == "list":
                    elements[-1].properties.append((tokens[4], _PLY_TYPES[tokens[3]], _PLY_TYPES[tokens[2]]))
                else:
                    raise ValueError("expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'")
                names = [name for name, _, _ in elements[-1].properties]
                if names.count(names[-1]) > 1:
                    raise ValueError(f"property {names[-1]!r} appears twice in element {elements[-1].name!r}")
            else:
                raise ValueError(f"unknown keyword {tokens[0]!r}")
        except KeyError as e:
            raise ValueError(f"{path}: header line {k}: unknown property type {e}: {line!r}") from None
        except ValueError as e:
            raise ValueError(f"{path}: header line {k}: {e}: {line!r}") from None
    if not seen_format:
        raise ValueError(f"{path}: the PLY header has no 'format' line")
    return order, elements, marker.end()


def _read_binary_element(path: Path, data: bytes, offset: int, element: _Element, order: str) -> tuple[dict, int]:
    if element.count == 0:
        return {name: np.zeros((0,), dtype=order + t) for name, t, _ in element.properties}, offset
    # The record layout, with each list's length taken from the first record (lengths must be constant).
    fields, pos = [], offset
    for name, t, count_t in element.properties:
        if count_t is None:
            fields.append((name, order + t))
            pos += np.dtype(t).itemsize
            continue
        if pos + np.dtype(count_t).itemsize > len(data):
            raise ValueError(f"{path}: byte offset {pos}: file truncated in element {element.name!r}")
        length = int(np.frombuffer(data, dtype=order + count_t, count=1, offset=pos)[0])
        if not 0 <= length <= (len(data) - pos) // np.dtype(t).itemsize:
            raise ValueError(f"{path}: byte offset {pos}: element {element.name!r}: list {name!r} has length "
                             f"{length}, " + ("negative" if length < 0 else
                                              f"more than the {len(data) - pos} bytes left in the file"))
        fields.append((f"{name}#count", order + count_t))
        fields.append((name, order + t, (length,)))
        pos += np.dtype(count_t).itemsize + length * np.dtype(t).itemsize
    dtype = np.dtype(fields)
    size = dtype.itemsize * element.count
    if offset + size > len(data):
        raise ValueError(f"{path}: file truncated: element {element.name!r} needs {size} bytes from byte offset "
                         f"{offset}, the file has {len(data) - offset} left")
    table = np.frombuffer(data, dtype=dtype, count=element.count, offset=offset)
    out = {}
    for name, _, count_t in element.properties:
        if count_t is not None and np.any(table[f"{name}#count"] != dtype[name].shape[0]):
            raise ValueError(f"{path}: element {element.name!r}: lists {name!r} of different lengths are not "
                             "supported (only constant lengths, e.g. triangles)")
        out[name] = table[name]
    return out, offset + size


def _read_ascii_elements(path: Path, body: bytes, elements: list[_Element]) -> list[dict]:
    try:
        tokens = body.decode("ascii").split()
    except UnicodeDecodeError:
        raise ValueError(f"{path}: the ASCII PLY body is not ASCII") from None
    pos = 0
    results = []
    for element in elements:
        if element.count == 0:
            results.append({name: np.zeros((0,), dtype=t) for name, t, _ in element.properties})
            continue
        columns, width = [], 0  # (name, type, first column, list length or None)
        for name, t, count_t in element.properties:
            if count_t is None:
                columns.append((name, t, width, None))
                width += 1
                continue
            try:
                length = int(tokens[pos + width])
            except (IndexError, ValueError):
                raise ValueError(f"{path}: ASCII body truncated or malformed in element {element.name!r}") from None
            if not 0 <= length <= len(tokens) - pos:
                raise ValueError(f"{path}: element {element.name!r}: list {name!r} has length {length}, "
                                 + ("negative" if length < 0 else
                                    f"more than the {len(tokens) - pos} values left in the file"))
            columns.append((name, t, width, length))
            width += 1 + length
        n_tokens = width * element.count
        if pos + n_tokens > len(tokens):
            raise ValueError(f"{path}: ASCII body truncated: element {element.name!r} needs {n_tokens} values, "
                             f"{len(tokens) - pos} left")
        try:
            block = np.array(tokens[pos:pos + n_tokens], dtype=np.float64).reshape(element.count, width)
        except ValueError as e:
            raise ValueError(f"{path}: element {element.name!r}: a value is not a number ({e})") from None
        out = {}
        for name, t, first, length in columns:
            if np.dtype(t).kind in "iu":  # an integer property: its values must be integers in range
                values = block[:, first:first + (1 if length is None else 1 + length)]
                info = np.iinfo(t)
                if not np.all(np.isfinite(values) & (values == np.round(values)) & (values >= info.min)
                              & (values <= info.max)):
                    raise ValueError(f"{path}: element {element.name!r}: property {name!r} ({np.dtype(t).name}) "
                                     "has a value that is not an integer in its range")
            if length is None:
                out[name] = block[:, first].astype(t)
            else:
                if np.any(block[:, first] != length):
                    raise ValueError(f"{path}: element {element.name!r}: lists {name!r} of different lengths "
                                     "are not supported (only constant lengths, e.g. triangles)")
                out[name] = block[:, first + 1:first + 1 + length].astype(t)
        results.append(out)
        pos += n_tokens
    if pos != len(tokens):
        raise ValueError(f"{path}: {len(tokens) - pos} values after the last element")
    return results


def read_ply(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a PLY file (binary little/big-endian or ASCII).

    Returns:
        A dict with ``points`` (N, 3) float64 (from x y z); ``normals`` (N, 3) float64 if nx ny nz are
        present; ``colors`` (N, 3) uint8 (red green blue), (N, 4) with alpha; every other vertex
        property under its own name with its file type (e.g. ``temperature`` float32); ``faces``
        (F, k) int32 from ``vertex_indices`` (or ``vertex_index``); properties of other elements as
        ``"ELEMENT.PROPERTY"``.
    Raises:
        ValueError: not a PLY file, a malformed header (naming the line), an element count larger
            than the body's size in bytes, a list length that is negative or beyond the file, a
            truncated or oversized body, lists of varying lengths, no vertex x y z.
    """
    path = Path(path)
    data = path.read_bytes()
    order, elements, start = _parse_header(path, data)
    if order is None:
        parsed = _read_ascii_elements(path, data[start:], elements)
    else:
        parsed, offset = [], start
        for element in elements:
            values, offset = _read_binary_element(path, data, offset, element, order)
            parsed.append(values)
        if offset != len(data):
            raise ValueError(f"{path}: {len(data) - offset} bytes after the last element (the header declares "
                             f"{offset} bytes in all, the file has {len(data)})")
    out: dict[str, np.ndarray] = {}
    for element, values in zip(elements, parsed, strict=True):
        if element.name == "vertex":
            out |= _vertex_arrays(path, values)
        elif element.name == "face":
            for name, arr in values.items():
                if name in ("vertex_indices", "vertex_index") and "faces" not in out:
                    out["faces"] = (np.asarray(arr, dtype=np.int32).reshape(element.count, -1) if element.count
                                    else np.zeros((0, 3), dtype=np.int32))
                else:
                    out[f"face.{name}"] = np.asarray(arr)
        else:
            out |= {f"{element.name}.{name}": np.asarray(arr) for name, arr in values.items()}
    if "points" not in out:
        raise ValueError(f"{path}: no vertex element with x y z properties")
    return out


def _vertex_arrays(path: Path, values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    def native(arr: np.ndarray) -> np.ndarray:
        arr = np.asarray(arr)
        return arr.astype(arr.dtype.newbyteorder("="))

    if not all(axis in values for axis in "xyz"):
        raise ValueError(f"{path}: the vertex element has no x y z properties")
    out = {"points": np.stack([values[a] for a in "xyz"], axis=1).astype(np.float64)}
    used = set("xyz")
    if all(name in values for name in ("nx", "ny", "nz")):
        out["normals"] = np.stack([values[a] for a in ("nx", "ny", "nz")], axis=1).astype(np.float64)
        used |= {"nx", "ny", "nz"}
    rgb = [name for name in ("red", "green", "blue", "alpha") if name in values]
    if rgb[:3] == ["red", "green", "blue"] and all(np.asarray(values[a]).dtype == np.uint8 for a in rgb):
        out["colors"] = np.stack([values[a] for a in rgb], axis=1).astype(np.uint8)
        used |= set(rgb)
    out |= {name: native(arr) for name, arr in values.items() if name not in used}
    return out
