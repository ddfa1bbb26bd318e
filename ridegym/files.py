"""Writing files safely: atomic replacement and figure export.

Every file ridegym writes (reports, figures, checkpoints, study results,
training runs) goes through :func:`atomic_write`: the content is written to a
new temporary file with a unique name in the target folder (created with
``O_EXCL``, so a planted file or symlink is never followed) and then renamed
over the target, so a reader sees the old file or the new one, never half of
one, and an interrupted write leaves no partial file behind.
"""

from __future__ import annotations

import io
import os
import tempfile
from typing import Callable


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
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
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


def figure_png(fig, dpi: int = 110) -> bytes:
    """A matplotlib figure as PNG bytes; the figure is closed."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def save_figure(fig, path: str, dpi: int = 110) -> None:
    """Write a matplotlib figure to ``path`` as PNG, atomically; the figure is closed."""
    atomic_write_bytes(path, figure_png(fig, dpi))
