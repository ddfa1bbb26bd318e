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


def test_replace_folder_is_all_or_nothing(tmp_path):
    out = tmp_path / "report"

    def build(files):
        def fill(folder):
            for name, text in files.items():
                with open(os.path.join(folder, name), "w") as f:
                    f.write(text)
        return fill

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
