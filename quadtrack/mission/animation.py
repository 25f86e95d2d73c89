"""The animation of a mission run: the top view beside the camera image (a GIF).

For a run of a rendering camera (``render: 1``) the image panel shows the camera's image,
re-rendered from the recorded poses with the Camera's own pure functions, with the detected
vertices and their virtual image (eq 37) overlaid.

The figure's static parts (axes, ticks, the target's whole path, legends) are drawn once;
each frame restores them and draws only what moves (matplotlib's blitting), and the frames
go to Pillow's GIF writer as they are made: a redraw of the whole figure twice per frame (as
``FuncAnimation.save`` does) took most of the time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fmus.guidance import PHASE_NAMES

from .figures import _Columns, plt  # figures selects the Agg backend first
from .spec import MissionSpec


def animate(
    result: np.ndarray,
    out_path: str | Path,
    spec: MissionSpec | None = None,
    fps: int = 10,
    speed: float = 4.0,
    camera_size=(640, 480),
    camera_values: dict | None = None,
    progress=None,
) -> Path:
    """GIF: top view (UAV, target, footprint) beside the camera image with the four features.

    One frame every ``speed / fps`` simulated seconds. ``camera_values``: the camera's
    parameters in the run (run.json ``component_values``); for a rendering camera
    (``render: 1``) the image panel shows the camera's image, re-rendered from the recorded
    poses with the Camera's own functions (:class:`_Rerender`), the detected vertices and
    their virtual image (eq 37). ``progress(done, total)``: called after each frame.
    """
    c = _Columns(result, spec)
    rerender = _Rerender.of(c, camera_values)
    if rerender is not None:
        camera_size = rerender.size
    dt = float(np.median(np.diff(c.t))) if len(c.t) > 1 else 1.0
    stride = max(1, int(round(speed / fps / dt)))
    frames = list(range(0, len(c.t), stride))
    fig, (top, image) = plt.subplots(1, 2, figsize=(10, 4.6))
    x, y = c("uav", "x"), c("uav", "y")
    xt, yt = c("target", "xt"), c("target", "yt")
    span = max(np.ptp(np.concatenate([x, xt])), np.ptp(np.concatenate([y, yt])), 10.0)
    cx, cy = (
        (np.min(np.concatenate([x, xt])) + np.max(np.concatenate([x, xt]))) / 2,
        (np.min(np.concatenate([y, yt])) + np.max(np.concatenate([y, yt]))) / 2,
    )
    top.set_xlim(cx - span / 2 - 2, cx + span / 2 + 2)
    top.set_ylim(cy - span / 2 - 2, cy + span / 2 + 2)
    top.set_aspect("equal")
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    top.plot(xt, yt, "k:", lw=0.5)
    (uav_path,) = top.plot([], [], "tab:blue", lw=1)
    (uav_dot,) = top.plot([], [], "o", color="tab:blue", label="UAV")
    (target_dot,) = top.plot([], [], "s", color="tab:red", label="target")
    footprint = plt.Circle((0, 0), 1, fill=False, color="tab:green", label="CCA")
    top.add_patch(footprint)
    top.legend(fontsize=8, loc="upper left")
    title = top.set_title("")
    image.set_xlim(0, camera_size[0])
    image.set_ylim(camera_size[1], 0)
    image.set_aspect("equal")
    image.set_xlabel("u [px]")
    image.set_ylabel("n [px]")
    image.set_title("camera image")
    picture = None
    if rerender is not None:
        blank = np.zeros(camera_size[::-1], dtype=np.uint8)
        extent = (0, camera_size[0], camera_size[1], 0)
        picture = image.imshow(blank, cmap="gray", vmin=0, vmax=255, extent=extent)
        (virtual,) = image.plot([], [], "o--", color="tab:cyan", lw=0.6, ms=2, label="virtual")
    (features,) = image.plot([], [], "s-", color="tab:red", ms=2, lw=0.6, label="detected")
    if rerender is not None:
        image.legend(fontsize=7, loc="lower right")

    def draw(k):
        uav_path.set_data(x[: k + 1], y[: k + 1])
        uav_dot.set_data([x[k]], [y[k]])
        target_dot.set_data([xt[k]], [yt[k]])
        footprint.center = (c("camera", "x_cca")[k], c("camera", "y_cca")[k])
        footprint.set_radius(max(c("camera", "r_cca")[k], 1e-3))
        phase = PHASE_NAMES.get(int(c("guidance", "phase")[k]), "?")
        title.set_text(f"t = {c.t[k]:5.1f} s, {phase}, z = {c('uav', 'z')[k]:4.1f} m")
        seen = c("camera", "visible")[k] > 0.5
        if rerender is not None:
            row = rerender.frame_row(k)
            picture.set_data(rerender.image(row))
            seen = rerender.detected(row)
            k = row  # the features of the frame shown
            virtual.set_data(*rerender.virtual(row) if seen else ([], []))
        if seen:
            u = [c("camera", f"u{i}")[k] for i in (1, 2, 3, 4, 1)]
            n = [c("camera", f"n{i}")[k] for i in (1, 2, 3, 4, 1)]
            features.set_data(u, n)
        else:
            features.set_data([], [])
        return uav_path, uav_dot, target_dot, footprint, features, title

    moving = [uav_path, uav_dot, target_dot, footprint, features, title]
    if rerender is not None:
        moving[:0] = [picture, virtual]  # the image below the vertices drawn over it
    out_path = Path(out_path)
    _write_gif(fig, moving, draw, frames, out_path, fps, progress)
    plt.close(fig)
    return out_path


def _write_gif(fig, moving: list, draw, frames: list[int], out_path: Path, fps: int,
               progress=None) -> None:  # fmt: skip
    """The GIF of ``frames``: the figure without the ``moving`` artists drawn once, then for
    each frame ``draw(k)``, the background restored and the moving artists drawn over it."""
    from PIL import Image

    for artist in moving:
        artist.set_animated(True)  # left out of the full draw: the background
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)

    def picture(k: int) -> np.ndarray:
        draw(k)
        canvas.restore_region(background)
        for artist in moving:
            fig.draw_artist(artist)
        return np.asarray(canvas.buffer_rgba())[..., :3]

    # one palette for every frame, the median cut of the first, middle and last frames (the
    # colours of every phase and the camera's greys; white comes out as (252, 253, 252)):
    # mapping a frame to it costs a thirtieth of its own median cut
    samples = [picture(frames[i]).copy() for i in sorted({0, len(frames) // 2, len(frames) - 1})]
    palette = Image.fromarray(np.vstack(samples)).quantize(256)
    images = []
    for done, k in enumerate(frames, start=1):
        frame = Image.fromarray(picture(k))
        images.append(frame.quantize(palette=palette, dither=Image.Dither.NONE))
        if progress is not None:
            progress(done, len(frames))
    images[0].save(out_path, format="GIF", save_all=True, append_images=images[1:],
                   duration=int(round(1000 / fps)), loop=0)  # fmt: skip


class _Rerender:
    """The images of a rendering camera's run, re-rendered from the recorded poses.

    A :class:`fmus.camera.CameraModel` with the run's camera parameters, its decoys placed
    around the recorded anchor (``camera.scene_xt0 ...``, else the first recorded target
    pose), renders frame ``k`` from the
    recorded row closest to the frame's time ``k / frame_rate`` (the record is sampled
    every 10 ms, the frames every 33 ms: the pose is at most half a record interval off).
    """

    def __init__(self, c: _Columns, camera):
        self.c, self.camera = c, camera
        self.size = (int(camera.width), int(camera.height))
        self.frames = c("camera", "frame").astype(int)
        self.pose = {n: c("uav", n) for n in ("x", "y", "z", "phi", "theta", "psi")}
        self.pose.update({n: c("target", n) for n in ("xt", "yt", "zt", "psit")})

    @classmethod
    def of(cls, c: _Columns, values: dict | None):
        """The re-renderer of a run whose camera has ``render: 1`` and recorded poses."""
        if not values or int(values.get("render", 0)) != 1:
            return None
        needed = [("uav", n) for n in ("x", "y", "z", "phi", "theta", "psi")]
        needed += [("target", n) for n in ("xt", "yt", "zt", "psit")] + [("camera", "frame")]
        if not all(c.has(role, name) for role, name in needed):
            return None
        from fmus.camera import CameraModel

        known = {v.name for v in CameraModel.VARIABLES}
        camera = CameraModel(**{k: v for k, v in values.items() if k in known})
        camera.initialize()
        # the decoys' anchor: the target's pose at the Camera's first step (recorded as
        # camera.scene_xt0 ...), else the first recorded target pose
        for name in ("xt", "yt", "psit"):
            column = f"scene_{name}0"
            source = c("camera", column) if c.has("camera", column) else c("target", name)
            camera.set(name, float(source[-1] if c.has("camera", column) else source[0]))
        camera.place_decoys()
        return cls(c, camera)

    def frame_row(self, k: int) -> int:
        """The recorded row closest to the time of the frame recorded at row ``k``."""
        t_frame = self.c.t[0] + self.frames[k] / float(self.camera.frame_rate)
        return int(np.clip(np.searchsorted(self.c.t, t_frame), 0, len(self.c.t) - 1))

    def image(self, row: int) -> np.ndarray:
        for name, column in self.pose.items():
            self.camera.set(name, float(column[row]))
        return self.camera.image(int(self.frames[row]))

    def detected(self, row: int) -> bool:
        name = "detected" if self.c.has("camera", "detected") else "visible"
        return bool(self.c("camera", name)[row] > 0.5)

    def virtual(self, row: int):
        """The detected vertices reprojected into the virtual camera (eq 37), closed."""
        from estimators.parameters import CameraIntrinsics
        from estimators.vision.equations import VisionError, reproject_virtual
        from fmus.model import table_values

        u = [self.c("camera", f"u{i}")[row] for i in (1, 2, 3, 4, 1)]
        n = [self.c("camera", f"n{i}")[row] for i in (1, 2, 3, 4, 1)]
        cam = table_values(CameraIntrinsics, self.camera)
        phi, theta = self.pose["phi"][row], self.pose["theta"][row]
        try:
            return reproject_virtual(u, n, phi, theta, cam)
        except VisionError:
            return [], []
