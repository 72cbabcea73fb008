"""Pictures of a trial: stills at every action state and at the verdict, and a video.

`Capture` is handed to `primdsl.sim.run.run_trial` (``capture=``) and renders offscreen
from the trial that runs (`attach`, then `tick` from the interpreter's per-tick hook,
`finish`), reading the physics only to draw it: a trial with pictures ends as the same
trial without. `prepare_gl` picks the OpenGL backend and must run before mujoco is
imported (`RenderError` when there is none); `video_available` tells whether the
``[video]`` extra is there. Files, cameras and lights: docs/scenes.md, "Pictures".
"""
from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path
from typing import Any

DEFAULT_SIZE = (640, 480)


class RenderError(Exception):
    """Offscreen rendering is not possible here (the message says why and what to do)."""


def prepare_gl() -> str:
    """Choose the offscreen OpenGL backend before mujoco is imported; returns it."""
    import ctypes.util
    import sys

    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen:
        return chosen
    if "mujoco" in sys.modules:  # too late to choose: mujoco read MUJOCO_GL when imported
        return ""
    if ctypes.util.find_library("EGL"):
        os.environ["MUJOCO_GL"] = "egl"
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    elif ctypes.util.find_library("OSMesa"):
        os.environ["MUJOCO_GL"] = "osmesa"
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
    else:
        raise RenderError("offscreen rendering needs EGL (libEGL, e.g. apt install libegl1) or OSMesa "
                          "(libOSMesa, e.g. apt install libosmesa6); neither was found")
    return os.environ["MUJOCO_GL"]


def check_gl() -> None:
    """Render one tiny frame, or raise `RenderError` with the reason."""
    import mujoco

    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='.1'/></worldbody></mujoco>")
    try:
        r = mujoco.Renderer(model, 8, 8)
        r.close()
    except Exception as exc:
        gl = os.environ.get("MUJOCO_GL", "(unset)")
        raise RenderError(f"offscreen rendering failed with MUJOCO_GL={gl}: {type(exc).__name__}: {exc}; "
                          "set MUJOCO_GL=egl or MUJOCO_GL=osmesa (with libEGL or libOSMesa installed)") from None


def video_available() -> bool:
    try:
        import imageio  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def write_png(path: str | Path, rgb: Any) -> None:
    """An RGB array (h, w, 3, uint8) as a PNG (zlib; no image library needed)."""
    h, w = int(rgb.shape[0]), int(rgb.shape[1])
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)[:60] or "state"


class Capture:
    """Stills and/or a video of one trial (see the module docstring). `stills` lists what
    was written (path, state, t); `frames` counts the video's frames; `size` is (w, h)."""

    def __init__(self, stills: str | Path | None = None, video: str | Path | None = None, *, fps: float = 30.0,
                 size: tuple[int, int] = DEFAULT_SIZE, camera: str = "default") -> None:
        self.stills_dir = Path(stills) if stills is not None else None
        self.video_path = Path(video) if video is not None else None
        self.fps, self.size, self.camera = float(fps), (int(size[0]), int(size[1])), camera
        self.stills, self.frames = [], 0
        self._renderer = self._writer = self._be = None
        self._last: str | None = None
        self._next_frame = 0.0

    # --- lifecycle
    def attach(self, backend: Any) -> None:
        """Open the renderer (and the video writer) on the trial's backend."""
        import mujoco

        self._be = backend
        m = backend.model
        w, h = self.size
        m.vis.global_.offwidth = max(int(m.vis.global_.offwidth), w)
        m.vis.global_.offheight = max(int(m.vis.global_.offheight), h)
        m.vis.headlight.ambient[:] = [max(a, 0.35) for a in m.vis.headlight.ambient]
        m.vis.headlight.diffuse[:] = [max(a, 0.5) for a in m.vis.headlight.diffuse]
        try:
            self._renderer = mujoco.Renderer(m, h, w)
        except Exception as exc:
            raise RenderError(f"cannot render offscreen (MUJOCO_GL={os.environ.get('MUJOCO_GL', '(unset)')}): "
                              f"{type(exc).__name__}: {exc}") from None
        for flag in ("mjRND_SHADOW", "mjRND_REFLECTION", "mjRND_SKYBOX"):  # a sixth of the time under llvmpipe
            self._renderer.scene.flags[getattr(mujoco.mjtRndFlag, flag)] = False
        if self.camera == "default":
            cam = mujoco.MjvCamera()
            origin = backend.origin
            palm = backend.palm_home
            reach = float(max(0.12, 1.6 * (abs(palm[2]) + 0.5 * max(abs(palm[0]), abs(palm[1])))))
            cam.lookat[:] = [origin[0] + 0.5 * palm[0], origin[1] + 0.5 * palm[1], origin[2] + 0.25 * palm[2]]
            cam.distance = reach * 2.2
            cam.azimuth, cam.elevation = 235.0, -22.0
            self._cam: Any = cam
        else:
            try:
                m.camera(self.camera)
            except KeyError:
                names = ["default"] + [m.camera(i).name for i in range(m.ncam)]
                raise RenderError(f"the scene has no camera {self.camera!r}; cameras: {', '.join(names)}") from None
            self._cam = self.camera
        if self.stills_dir is not None:
            self.stills_dir.mkdir(parents=True, exist_ok=True)
        if self.video_path is not None:
            import imageio.v2 as imageio

            self.video_path.parent.mkdir(parents=True, exist_ok=True)
            self._writer = imageio.get_writer(str(self.video_path), fps=self.fps, codec="libx264",
                                              macro_block_size=8, pixelformat="yuv420p", quality=7)

    def _render(self) -> Any:
        r = self._renderer
        r.update_scene(self._be.data, camera=self._cam)
        return r.render()

    def tick(self, it: Any) -> None:
        """The interpreter's per-tick hook: a still on a state entry, video frames on time."""
        if self._renderer is None:
            return
        name = it.cur.name
        if self.stills_dir is not None and name != self._last:
            self._still(name, float(it.t))
        self._last = name
        if self._writer is not None and it.t >= self._next_frame:
            self._writer.append_data(self._render())
            self.frames += 1
            self._next_frame += 1.0 / self.fps

    def _still(self, label: str, t: float) -> None:
        path = self.stills_dir / f"{len(self.stills):02d}_{_safe(label)}.png"  # type: ignore[operator]
        write_png(path, self._render())
        self.stills.append({"path": str(path), "state": label, "t": round(t, 4)})

    def finish(self, verdict: Any = None) -> None:
        """The verdict's still and the video's last frame; closes everything."""
        try:
            if self._renderer is not None:
                t = float(self._be.time()) if self._be is not None else 0.0
                if self.stills_dir is not None:
                    self._still("verdict", t)
                if self._writer is not None:
                    self._writer.append_data(self._render())
                    self.frames += 1
        finally:
            self.close()

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def record(self) -> dict[str, Any]:
        """What was written (for the run's summary)."""
        out: dict[str, Any] = {}
        if self.stills_dir is not None:
            out["stills"] = list(self.stills)
        if self.video_path is not None:
            out["video"] = {"path": str(self.video_path), "frames": self.frames, "fps": self.fps}
        return out
