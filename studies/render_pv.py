"""Off-screen VTK rendering of run frames through pyvista, into matplotlib axes.

:class:`PanelRenderer` renders the zoom window of :func:`studies.frames.draw` — particles as
shaded spheres one fine spacing across, the FE mesh with its cell edges — with a parallel
camera whose view is exactly that window, and shows the image in the axes with the window as
its extent, so axes in mm, titles, the tool outline and the colour bar stay matplotlib's.
pyvista renders off-screen (``pyvista.OFF_SCREEN``; EGL or OSMesa, no display needed).
"""

from __future__ import annotations

import numpy as np

from studies.frames import TOOL_COLOUR

SUPERSAMPLE = 2  # render at this many pixels per axes pixel, then let imshow filter it down


class PanelRenderer:
    """One off-screen plotter per panel (``key``), reused frame after frame."""

    def __init__(self, *, cmap="viridis", vmin=0.0, vmax=1.0, zoom=(5, 3, 3, 6)):
        import pyvista as pv

        pv.OFF_SCREEN = True
        # VTK tries an X display before EGL/OSMesa and warns when there is none: errors only
        pv.vtk_verbosity("error")
        self.pv = pv
        self.cmap, self.clim, self.zoom = cmap, (vmin, vmax), zoom
        self.plotters: dict = {}

    def _plotter(self, key, size):
        p = self.plotters.get(key)
        if p is not None and tuple(p.window_size) != tuple(size):
            p.close()
            p = None
        if p is None:
            p = self.pv.Plotter(off_screen=True, window_size=list(size))
            p.set_background("white")
            self.plotters[key] = p
        return p

    def image(self, frame, scene, *, field="eqps", key=0, width_px=800) -> np.ndarray:
        """RGB image (h, w, 3) of ``frame`` over the zoom window, ``width_px`` wide."""
        pv = self.pv
        t0 = scene.t0 * 1e3
        x0, x1 = -self.zoom[0] * t0, self.zoom[1] * t0
        y0, y1 = -self.zoom[2] * t0, self.zoom[3] * t0
        size = (int(width_px), int(round(width_px * (y1 - y0) / (x1 - x0))))
        p = self._plotter(key, size)
        p.clear_actors()
        vals, where = frame.field(field)
        xyz = np.column_stack([frame.points * 1e3, np.zeros(len(frame.points))])
        bar = dict(show_scalar_bar=False, cmap=self.cmap, clim=self.clim)
        if frame.triangles is None:
            body = np.asarray(frame.point_data.get("body", np.zeros(len(xyz))))
            wp = body == 0
            d_px = max(scene.fine_spacing * 1e3 / (x1 - x0) * size[0], 1.0)
            if (~wp).any():
                p.add_mesh(pv.PolyData(xyz[~wp]), color=TOOL_COLOUR, point_size=d_px,
                           render_points_as_spheres=True)
            cloud = pv.PolyData(xyz[wp])
            cloud.point_data[field] = np.asarray(vals)[wp]
            p.add_mesh(cloud, scalars=field, point_size=d_px, render_points_as_spheres=True,
                       **bar)
        else:
            tri = np.asarray(frame.triangles)
            alive = np.asarray(frame.cell_data.get("alive", np.ones(len(tri)))) > 0.5
            body = np.asarray(frame.cell_data.get("body", np.zeros(len(tri))))
            wp, tool = alive & (body == 0), alive & (body != 0)

            def mesh(cells):
                faces = np.column_stack([np.full(cells.sum(), 3), tri[cells]]).ravel()
                return pv.PolyData(xyz, faces=faces)

            edges = dict(show_edges=True, edge_color="#333333", line_width=0.5, lighting=False)
            if tool.any():
                p.add_mesh(mesh(tool), color=TOOL_COLOUR, **edges)
            m = mesh(wp)
            if where == "cell":
                m.cell_data[field] = np.asarray(vals)[wp]
            else:
                m.point_data[field] = np.asarray(vals)
            p.add_mesh(m, scalars=field, preference=where, **bar, **edges)
        cam = p.camera
        cam.parallel_projection = True
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        cam.focal_point, cam.position, cam.up = (cx, cy, 0.0), (cx, cy, 10.0), (0.0, 1.0, 0.0)
        cam.parallel_scale = (y1 - y0) / 2
        p.reset_camera_clipping_range()
        return p.screenshot(return_img=True)

    def draw(self, ax, frame, scene, *, field="eqps", title="", key=0):
        """Like :func:`studies.frames.draw`, the frame rendered by VTK; returns the image."""
        import matplotlib.patches as mpatches

        t0 = scene.t0 * 1e3
        ext = (-self.zoom[0] * t0, self.zoom[1] * t0, -self.zoom[2] * t0, self.zoom[3] * t0)
        w = ax.get_window_extent().width * SUPERSAMPLE
        img = self.image(frame, scene, field=field, key=key, width_px=max(int(w), 64))
        art = ax.imshow(img, extent=ext, origin="upper", interpolation="antialiased")
        poly = scene.tool.polygon() * 1e3
        ax.add_patch(mpatches.Polygon(poly, closed=True, fill=not scene.tool.elastic,
                                      facecolor=TOOL_COLOUR, edgecolor="0.3", lw=0.8, zorder=3))
        ax.set_xlim(ext[0], ext[1])
        ax.set_ylim(ext[2], ext[3])
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        if title:
            ax.set_title(title, fontsize=9)
        return art

    def close(self):
        for p in self.plotters.values():
            p.close()
        self.plotters.clear()
