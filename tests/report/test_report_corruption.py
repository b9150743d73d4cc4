"""A corrupt database or model: ``photogram report`` says which file is unreadable and how to recover,
exits 1 and leaves the good report.html as it was; a readable workspace without a model still gets a
page with the right cause (issue 17)."""

from __future__ import annotations

import shutil
import sqlite3

import numpy as np
import pytest

from photogram.cli import main
from photogram.report import UnreadableWorkspaceError, gather_report_data, write_report


@pytest.fixture(scope="module")
def reported(room_workspace, tmp_path_factory):
    """A copy of the room workspace with its database checkpointed (no WAL) and a good report.html."""
    root = tmp_path_factory.mktemp("reported") / "ws"
    shutil.copytree(room_workspace, root)
    with sqlite3.connect(root / "database.db") as db:  # everything in database.db, so that damage to it counts
        db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
        db.execute("PRAGMA journal_mode=DELETE")
    db.close()
    assert main(["report", str(root)]) == 0
    assert "photogram-scene" in (root / "report.html").read_text()
    return root


@pytest.fixture()
def workspace(reported, tmp_path):
    root = tmp_path / "ws"
    shutil.copytree(reported, root)
    return root


def _random(path, seed: int = 0) -> None:
    path.write_bytes(np.random.default_rng(seed).bytes(path.stat().st_size))


def _truncate(path, fraction: float = 0.5) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])


def _report_fails(root, capsys) -> str:
    page = (root / "report.html").read_bytes()
    assert main(["report", str(root)]) == 1
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("photogram report: error:"), err
    assert "Traceback" not in err and not captured.out
    assert (root / "report.html").read_bytes() == page  # the good page is untouched
    assert "report.html is left as it was" in err
    return err


@pytest.mark.parametrize("damage", [_random, _truncate, lambda p: p.write_bytes(b"")],
                         ids=["random-bytes", "truncated", "empty"])
def test_corrupt_database(workspace, capsys, damage) -> None:
    damage(workspace / "database.db")
    err = _report_fails(workspace, capsys)
    assert "the database is unreadable" in err and str(workspace / "database.db") in err
    assert "the models in sparse/ are intact" in err and "re-run `photogram reconstruct`" in err
    assert "initial pair" not in err and "0 models" not in err


@pytest.mark.parametrize("name", ["cameras.bin", "images.bin", "points3D.bin"])
@pytest.mark.parametrize("damage", [_random, _truncate], ids=["random-bytes", "truncated"])
def test_corrupt_model(workspace, capsys, name, damage) -> None:
    damage(workspace / "sparse" / "0" / name)
    err = _report_fails(workspace, capsys)
    assert "model sparse/0 is unreadable" in err and name in err
    assert f"re-run `photogram map {workspace}`" in err
    assert "initial pair" not in err


def test_database_and_model_both_corrupt(workspace, capsys) -> None:
    _random(workspace / "database.db")
    _truncate(workspace / "sparse" / "0" / "points3D.bin")
    err = _report_fails(workspace, capsys)
    assert "the database is unreadable" in err and "model sparse/0 is unreadable" in err
    assert "intact" not in err  # the model is not


def test_write_report_raises_a_value_error_for_reconstruct(workspace, tmp_path) -> None:
    """reconstruct catches ValueError/OSError around write_report and warns: keep that contract."""
    _truncate(workspace / "sparse" / "0" / "images.bin")
    with pytest.raises(UnreadableWorkspaceError, match=r"images\.bin") as err:
        write_report(workspace, tmp_path / "new.html")
    assert isinstance(err.value, ValueError)
    assert not (tmp_path / "new.html").exists()
    data = gather_report_data(workspace)  # gathering records it without raising
    assert data.unreadable and not data.models
    assert not any("initial pair" in p for p in data.problems)


def test_readable_workspace_without_a_model_still_gets_a_page(workspace, capsys) -> None:
    shutil.rmtree(workspace / "sparse")
    assert main(["report", str(workspace)]) == 0
    page = (workspace / "report.html").read_text()
    assert "the mapper found no initial pair" in page and "unreadable" not in page
    assert "photogram-scene" not in page
    assert "report.html" in capsys.readouterr().out
    assert not gather_report_data(workspace).unreadable
