"""Radiance-field tests: skipped as a whole without torch (the optional extra photogram[radiance])."""

from __future__ import annotations

import pytest

pytest.importorskip("torch", reason="the radiance field needs torch: pip install 'photogram[radiance]'")
