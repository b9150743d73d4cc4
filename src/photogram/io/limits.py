"""Size bounds that every file reader applies to the counts and sizes it reads (issue 17).

A count read from a file must not size an allocation or a loop without a bound: counts of records
are checked against the bytes (or lines) that are actually there, and image sizes against
:data:`MAX_IMAGE_SIDE`, so a corrupt file fails fast with a clear error instead of allocating
width x height pixels or looping for hours.
"""

from __future__ import annotations

MAX_IMAGE_SIDE = 1 << 18
"""Largest image width or height (pixels) a camera file may give: 262144, far above any camera
(gigapixel panoramas included), far below sizes whose width x height arrays cannot be allocated."""


def check_image_size(width: object, height: object, where: str) -> tuple[int, int]:
    """(width, height) as ints when both are integers in 1..MAX_IMAGE_SIDE.

    Args:
        width, height: the values read (int, float or numpy scalar).
        where: the file (and line or offset) for the message.
    Raises:
        ValueError: "where: ..." for a non-integer, non-positive or oversized value.
    """
    out = []
    for name, value in (("width", width), ("height", height)):
        try:
            number = float(value)
            ok = number == int(number) and 1 <= number <= MAX_IMAGE_SIDE
        except (TypeError, ValueError, OverflowError):
            ok = False
        if not ok:
            raise ValueError(f"{where}: image {name} must be an integer in 1..{MAX_IMAGE_SIDE}, got {value}")
        out.append(int(number))
    return out[0], out[1]
