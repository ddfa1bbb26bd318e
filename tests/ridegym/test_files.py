"""Atomic writes: unique temporary names that never follow a planted link; whole-folder replacement."""

import json
import os

import pytest

from ridegym.files import MANIFEST, atomic_write_bytes, replace_folder


def test_atomic_write_never_follows_a_planted_symlink(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    for name in (".tmp-model.zip", ".tmp-out.bin", ".tmp--out.bin"):  # the old fixed names, and a guess
        os.symlink(victim, tmp_path / name)
    atomic_write_bytes(str(tmp_path / "out.bin"), b"new")
    assert (tmp_path / "out.bin").read_bytes() == b"new" and victim.read_text() == "keep me"
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".tmp-") and not os.path.islink(tmp_path / p)]


def _writer(files):
    """A ``build`` for :func:`replace_folder` that writes ``files`` (name -> text)."""
    def write(folder):
        for name, text in files.items():
            with open(os.path.join(folder, name), "w") as f:
                f.write(text)
    return write


def test_replace_folder_is_all_or_nothing(tmp_path):
    out = tmp_path / "report"
    build = _writer

    replace_folder(str(out), build({"a.md": "first", "fig.png": "x"}))
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["complete"] and set(manifest["files"]) == {"a.md", "fig.png"}

    def broken(folder):
        build({"a.md": "second"})(folder)
        raise RuntimeError("killed half-way")

    with pytest.raises(RuntimeError):
        replace_folder(str(out), broken)
    assert (out / "a.md").read_text() == "first" and (out / "fig.png").exists()  # the old report, whole
    replace_folder(str(out), build({"b.md": "third"}))
    assert sorted(os.listdir(out)) == [MANIFEST, "b.md"]  # nothing of the old set is mixed in
    assert [p for p in os.listdir(tmp_path) if p.startswith(".")] == []


def test_replace_folder_keeps_what_the_user_added(tmp_path):
    """Issue 30: only what the previous manifest lists is replaced. The user's notes and folders stay in place
    (in no manifest); a file whose name the new set writes is moved aside, with a warning naming where."""
    out = tmp_path / "report"
    fill = _writer
    replace_folder(str(out), fill({"report.md": "first"}))
    (out / "notes.md").write_text("mine")
    (out / "figs").mkdir()
    (out / "figs" / "x.png").write_text("my figure")
    (out / "verdict.md").write_text("my own verdict")
    with pytest.warns(UserWarning, match=r"moved to .*report\.kept-"):
        kept = replace_folder(str(out), fill({"report.md": "second", "verdict.md": "the report's"}))
    assert sorted(kept) == ["figs", "notes.md", "verdict.md"]
    assert (out / "notes.md").read_text() == "mine" and (out / "figs" / "x.png").read_text() == "my figure"
    assert (out / "report.md").read_text() == "second" and (out / "verdict.md").read_text() == "the report's"
    aside = [p for p in tmp_path.iterdir() if p.name.startswith("report.kept-")]
    assert len(aside) == 1 and (aside[0] / "verdict.md").read_text() == "my own verdict"
    manifest = json.loads((out / MANIFEST).read_text())
    assert set(manifest["files"]) == {"report.md", "verdict.md"}
    replace_folder(str(out), fill({"report.md": "third"}))  # the user's files are still not the report's
    assert (out / "notes.md").read_text() == "mine" and not (out / "verdict.md").exists()
    assert [p for p in os.listdir(tmp_path) if p.startswith(".")] == []
