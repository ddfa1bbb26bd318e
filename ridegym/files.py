"""Writing files safely: atomic replacement and figure export.

Every file ridegym writes (reports, figures, checkpoints, study results,
training runs) goes through :func:`atomic_write`: the content is written to a
new temporary file with a unique name in the target folder (created with
``O_EXCL``, so a planted file or symlink is never followed) and then renamed
over the target, so a reader sees the old file or the new one, never half of
one, and an interrupted write leaves no partial file behind.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from typing import Any

_UMASK = os.umask(0o022)  # the process's umask, read once (reading it means setting it)
os.umask(_UMASK)


def check_output(path: str | os.PathLike[str], what: str = "output", folder: bool = False) -> str:
    """``path`` as a writable output target, checked before any work (the command line calls it for every
    ``--out``, ``--plot`` and ``--checkpoint``): not empty, no file in the way of a folder on its path, and
    a file can be created in the nearest folder that exists (a probe file, removed at once). ``folder``: the
    target is a folder (a report), else a file. Returns the path; ValueError naming it and why not."""
    if not isinstance(path, (str, os.PathLike)) or not str(path).strip():
        raise ValueError(f"{what} {path!r} must be a path ({'a folder' if folder else 'a file'}), not empty")
    path = os.fspath(path)
    full = os.path.abspath(path)
    if os.path.isdir(full) and not folder:
        raise ValueError(f"{what} {path!r} is a folder; give a file name")
    if os.path.exists(full) and folder and not os.path.isdir(full):
        raise ValueError(f"{what} {path!r} is a file; give a folder")
    parent = os.path.dirname(full) if not folder else full
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise ValueError(f"{what} {path!r}: {parent!r} is not a folder, so nothing can be written below it")
    try:
        fd, probe = tempfile.mkstemp(prefix=".ridegym-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ValueError(f"{what} {path!r}: cannot write in {parent!r} ({e.strerror or e})") from None
    return path


def read_json(path: str, what: str = "file", max_bytes: int = 16 * 1024 ** 2, kind: type | None = dict) -> Any:
    """The JSON content of ``path``: a regular file (not a link to a device, a FIFO or a folder) of at most
    ``max_bytes``, parsed, and of type ``kind`` (None: any). ValueError naming the file and what is wrong."""
    real = os.path.realpath(path)
    if not os.path.isfile(real):
        raise ValueError(f"{what} {path} is not a regular file" + (f" (it points to {real})" if real != os.path.abspath(path)
                                                                   else ""))
    size = os.path.getsize(real)
    if size > max_bytes:
        raise ValueError(f"{what} {path} is {size / 2**20:.1f} MiB, more than the {max_bytes / 2**20:g} MiB a "
                         f"{what} may be")
    try:
        with open(real, "rb") as fh:
            data = json.loads(fh.read(max_bytes + 1).decode("utf-8"))
    except (OSError, ValueError, UnicodeDecodeError) as e:
        raise ValueError(f"{what} {path} is not valid JSON ({type(e).__name__}: {e})") from None
    if kind is not None and not isinstance(data, kind):
        raise ValueError(f"{what} {path} must hold a JSON {'object' if kind is dict else kind.__name__}, "
                         f"not {type(data).__name__}")
    return data


def atomic_write(path: str, write: Callable[[str], None]) -> None:
    """Create ``path`` atomically: ``write(tmp_path)`` fills a fresh temporary file, which then replaces ``path``.

    The temporary file lives in the target's folder (created if missing) and
    keeps the target's suffix, so writers that add or check a suffix (SB3's
    ``save``, ``numpy.savez``) write exactly to it. The file gets the usual
    read permissions (0666 less the umask), not mkstemp's 0600.
    """
    folder = os.path.dirname(os.path.abspath(path)) or "."
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix="-" + os.path.basename(path))
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        if os.path.lexists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_bytes(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write`)."""

    def write(tmp: str) -> None:
        with open(tmp, "wb") as f:
            f.write(data)

    atomic_write(path, write)


def atomic_write_text(path: str, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def figure_png(fig: Any, dpi: int = 110) -> bytes:
    """A matplotlib figure as PNG bytes; the figure is closed."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def save_figure(fig: Any, path: str, dpi: int = 110) -> None:
    """Write a matplotlib figure to ``path`` as PNG, atomically; the figure is closed."""
    atomic_write_bytes(path, figure_png(fig, dpi))


MANIFEST = "MANIFEST.json"


def replace_folder(out_dir: str, build: Callable[[str], None], *, name: str = "report") -> list[str]:
    """Make ``out_dir`` hold what ``build(folder)`` writes in place of the previous set, in one step, keeping
    what the user added.

    ``build`` fills a new folder beside ``out_dir`` (a unique name, so two runs never share it);
    a ``MANIFEST.json`` listing every file with its size and SHA-256 is added, then the old
    folder is renamed away, the new one renamed in and the old one deleted. If ``build`` fails or
    the process is killed, ``out_dir`` still holds the previous complete set (a leftover
    ``.tmp-*`` folder beside it can be deleted); a folder without a manifest never passes for a
    finished report.

    Only what the previous ``MANIFEST.json`` lists is replaced: anything else in ``out_dir`` (the user's notes
    or figures) is moved into the new set unchanged, and listed in no manifest. One whose name the new set
    also writes is moved aside into ``OUT_DIR.kept-TIMESTAMP/`` and a warning says where. Returns the names
    kept. (``name``: what the folder holds, for the messages.) Killed between the swap and that move, the
    user's files are in the ``.old-*`` folder beside ``out_dir``, which is deleted only once they are out.
    """
    out = os.path.abspath(out_dir)
    parent = os.path.dirname(out)
    os.makedirs(parent, exist_ok=True)
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"{out_dir!r} exists and is not a folder")
    previous = _manifest_files(out, out_dir, name)
    tmp = tempfile.mkdtemp(dir=parent, prefix=".tmp-" + os.path.basename(out) + "-")
    old = None
    try:
        build(tmp)
        files = {}
        for entry in sorted(os.listdir(tmp)):
            with open(os.path.join(tmp, entry), "rb") as f:
                data = f.read()
            files[entry] = {"bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()}
        write_json(os.path.join(tmp, MANIFEST), {"complete": True, "files": files})
        os.chmod(tmp, 0o777 & ~_UMASK)  # mkdtemp makes 0700; a report is for reading
        if os.path.isdir(out):
            old = tempfile.mkdtemp(dir=parent, prefix=".old-" + os.path.basename(out) + "-")
            os.rmdir(old)
            os.replace(out, old)
        os.replace(tmp, out)
    except BaseException:
        if os.path.isdir(tmp):
            shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and not os.path.exists(out) and os.path.isdir(old):
            os.replace(old, out)  # put the previous report back
        raise
    if old is None:
        return []
    kept = _keep_user_files(old, out, previous, out_dir, name)
    return kept


def _manifest_files(out: str, out_dir: str, name: str) -> set[str]:
    """The names the manifest of the finished set in ``out`` lists (none for an empty or missing folder)."""
    if not os.path.isdir(out) or not os.listdir(out):
        return set()
    path = os.path.join(out, MANIFEST)
    if not os.path.isfile(path):
        raise ValueError(f"{out_dir!r} holds files that are not a ridegym {name} (no {MANIFEST}); give a new or "
                         f"empty folder")
    try:
        with open(path) as f:
            return set(json.load(f)["files"]) | {MANIFEST}
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ValueError(f"{path!r} is damaged ({e}); move the folder's own files out and remove it, or give "
                         f"another folder") from None


def _keep_user_files(old: str, out: str, previous: set[str], out_dir: str, name: str) -> list[str]:
    """Move what the user added to the old set (not in its manifest) into the new one, or aside on a clash;
    then delete the old set. A file that cannot be moved leaves the old set in place, with a warning."""
    import warnings

    kept, aside, stuck = [], None, []
    for entry in sorted(os.listdir(old)):
        if entry in previous:
            continue
        target = os.path.join(out, entry)
        if os.path.lexists(target):
            if aside is None:
                aside = f"{out}.kept-{time.strftime('%Y%m%d-%H%M%S')}"
                os.makedirs(aside, exist_ok=True)
            target = os.path.join(aside, entry)
        try:
            os.replace(os.path.join(old, entry), target)
            kept.append(entry)
        except OSError:
            stuck.append(entry)
    if aside is not None:
        warnings.warn(f"{out_dir}: your files whose names the new {name} also writes were moved to {aside}",
                      UserWarning, stacklevel=3)
    if stuck:
        warnings.warn(f"{out_dir}: could not move {', '.join(stuck)} into the new {name}; they are in {old}",
                      UserWarning, stacklevel=3)
    else:
        shutil.rmtree(old, ignore_errors=True)
    return kept


def finite_json(o: Any) -> Any:
    """``o`` with every non-finite float replaced by None (JSON has no NaN or infinity: a browser's
    ``JSON.parse`` refuses them), numpy scalars and arrays made plain; for ``json.dumps(..., allow_nan=False)``."""
    import math
    from collections.abc import Mapping

    import numpy as np

    if isinstance(o, Mapping):  # a dict, or a typed result that reads as one (agents.SeatUnderUncertainty)
        return {k: finite_json(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [finite_json(v) for v in o]
    if isinstance(o, np.ndarray):
        return finite_json(o.tolist())
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def write_json(path: str, obj: Any, *, indent: int | None = 1, default: Callable[[Any], Any] | None = None) -> None:
    """Write ``obj`` as strict JSON to ``path``, atomically: :func:`finite_json` first (NaN and infinities as
    null, numpy values plain), then ``json.dumps(allow_nan=False)``; ``default`` turns any other object into a
    JSON value (None: such an object is a TypeError). How the packages write their JSON files."""
    import json

    atomic_write_text(path, json.dumps(finite_json(obj), indent=indent, default=default, allow_nan=False) + "\n")


__all__ = ["check_output", "read_json", "atomic_write", "atomic_write_bytes", "atomic_write_text",
           "figure_png", "save_figure", "MANIFEST", "replace_folder", "finite_json", "write_json"]
