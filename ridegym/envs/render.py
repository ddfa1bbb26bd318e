"""Side view of road, car body, seat and occupant for ``render_mode="rgb_array"``."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .. import kernel

if TYPE_CHECKING:
    from ..simulator import Simulator

    class _Core(Protocol):
        """What the side view reads of a :class:`ridegym.envs.core.SeatControlCore` (a module of the same layer,
        which this one does not import)."""

        @property
        def sim(self) -> Simulator: ...

        def running_ride_index(self) -> np.ndarray: ...

    class _RendersCore(Protocol):
        """The environment :class:`RendersFirstMember` is mixed into: its render mode, renderer and core."""

        render_mode: str | None
        _renderer: SideView | None

        @property
        def core(self) -> _Core: ...

EXAGGERATE = 3.0  # motions (and pitch) are drawn 3x so that a comfortable ride is still visible


class RendersFirstMember:
    """Mixin: ``render()`` draws member 0 of ``self.core`` when ``render_mode == "rgb_array"``."""

    render_mode: str | None = None
    _renderer: SideView | None = None

    def render(self: _RendersCore) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        self._renderer = self._renderer or SideView()
        return self._renderer.draw(self.core, 0)

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class SideView:
    """Draws one member of a :class:`SeatControlCore` into an (H, W, 3) uint8 array."""

    def __init__(self, width_px: int = 640, height_px: int = 400):
        import matplotlib

        matplotlib.use("Agg", force=False)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.fig = Figure(figsize=(width_px / 100, height_px / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes((0, 0, 1, 1))

    def draw(self, core: _Core, b: int) -> np.ndarray:
        sim = core.sim
        p = sim.P[b]
        y = sim.Y[b]
        ax = self.ax
        ax.clear()
        ax.set_xlim(-2.6, 2.6)
        ax.set_ylim(-0.45, 2.0)
        ax.set_aspect("equal")
        ax.axis("off")
        a, bb, xi = p[kernel.P_A], p[kernel.P_B], p[kernel.P_XI]
        t = sim.member_time()[b]
        x_rear = p[kernel.P_XSTART] + sim.speed[b] * t
        xs = np.linspace(-2.6, 2.6, 200)
        road = np.interp(x_rear + bb + xs,  # the roads: an environment's simulator has them (not None)
                         sim.roads.x0 + sim.roads.dx * np.arange(sim.roads.z.shape[1]),  # type: ignore[union-attr]
                         sim.roads.z[b])  # type: ignore[union-attr]
        E = EXAGGERATE
        ax.fill_between(xs, -0.45, E * road - 0.3, color="0.55")
        r_w = 0.32
        for xw, zu in ((a, y[2]), (-bb, y[3])):
            ax.add_patch(_circle(xw, E * zu - 0.3 + r_w, r_w, "0.15"))
        zc, th = E * y[0] + 0.55, E * y[1]
        body = np.array([[-2.3, -0.15], [2.2, -0.15], [2.2, 0.35], [1.0, 0.45], [0.4, 1.05],
                         [-1.6, 1.05], [-2.3, 0.45], [-2.3, -0.15]])
        R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        pts = body @ R.T + [0.0, zc]
        ax.fill(pts[:, 0], pts[:, 1], color="#9ecae1", alpha=0.6, lw=1.5, ec="#3182bd")
        # seat and occupant, drawn at the seat's place on the body
        hip0 = np.array([xi, zc + 0.15])
        seat_z = E * (y[4] if sim.seat != "rigid" else y[0] + xi * y[1])
        q = y[5:10]
        hip = hip0 + [q[0] * E, q[1] * E]
        ax.plot([xi - 0.1, xi + 0.45], [hip0[1] - 0.09 + seat_z] * 2, color="0.3", lw=5)  # seat pan
        beta = p[kernel.P_BETA]
        back = hip0 + [-0.12, seat_z] + np.outer([0.0, 0.65], [math.cos(beta), math.sin(beta)])
        ax.plot(back[:, 0], back[:, 1], color="0.3", lw=5)
        knee = hip + p[kernel.P_LTH] * np.array([math.cos(q[2]), math.sin(q[2])])
        neck = hip + p[kernel.P_LTR] * np.array([math.cos(q[3]), math.sin(q[3])])
        head = neck + p[kernel.P_LH] * np.array([math.cos(q[4]), math.sin(q[4])])
        ax.plot([hip[0], knee[0]], [hip[1], knee[1]], color="#e6550d", lw=7, solid_capstyle="round")
        ax.plot([hip[0], neck[0]], [hip[1], neck[1]], color="#e6550d", lw=9, solid_capstyle="round")
        centre = 0.5 * (neck + head)
        ax.add_patch(_circle(centre[0], centre[1], 0.1, "#fdae6b"))
        ax.text(-2.5, 1.85, f"t = {t:5.2f} s   force {y[20]:6.0f} N   ride index "
                f"{core.running_ride_index()[b]:.3f} m/s$^2$   (motion x{E:g})", fontsize=8)
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        self.fig.clear()


def _circle(x, z, r, color):
    from matplotlib.patches import Circle

    return Circle((x, z), r, color=color)


__all__ = ["EXAGGERATE", "RendersFirstMember", "SideView"]
