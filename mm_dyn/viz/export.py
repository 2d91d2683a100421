"""Pages and pictures: self-contained HTML export, headless-Chromium screenshots, the ``mm-dyn view`` command."""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..exceptions import InvalidArgumentError
from .scene import COLORS, ViewerError
from .viewer import Viewer, _as_points, _trajectory_arrays

BROWSER_HINT = (
    "a headless Chromium is needed to render the page: on Debian/Ubuntu `apt-get install -y chromium`, "
    "elsewhere install Google Chrome or Chromium and pass its executable as browser=..."
)
_BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")


def find_browser() -> str | None:
    """The first Chromium-family executable on the PATH (``chromium``, ``google-chrome``, ...), or ``None``."""
    import shutil  # noqa: PLC0415

    for name in _BROWSERS:
        exe = shutil.which(name)
        if exe:
            return exe
    return None


def screenshot(
    html: str | os.PathLike,
    png: str | os.PathLike,
    *,
    width: int = 800,
    height: int = 600,
    wait_ms: int = 4000,
    browser: str | None = None,
    offline: bool = True,
    timeout_s: float = 45.0,
    attempts: int = 3,
) -> Path:
    """Render an HTML page (e.g. from :func:`export_html`) to a PNG with headless Chromium.

    WebGL runs on Chromium's software rasteriser (SwiftShader), so no GPU or
    display is needed. ``wait_ms`` of virtual time pass before the picture is
    taken: an animation is shown at about that time after the page loaded
    (after its end it rests on its last frame).

    Args:
        html: The page.
        png: Output image (parent folders created).
        width, height: Window size [px].
        wait_ms: Virtual time budget [ms].
        browser: Chromium executable (default: :func:`find_browser`).
        offline: Route every network request to a closed port, so the picture
            proves the page needs no network.
        timeout_s: Wall-clock limit of one attempt [s]. A picture takes 4–10 s on
            two busy cores.
        attempts: How many times to start Chromium. Its virtual-time mode now and then
            never finishes and writes nothing (about one start in ten with both cores
            busy, none seen on an idle machine). An attempt that passes ``timeout_s``
            is killed with its child processes and started again with a fresh profile.

    Returns:
        The PNG path.

    Raises:
        ViewerError: no browser, or it failed (its output in the message), or every
            attempt passed ``timeout_s``.
    """
    exe = browser or find_browser()
    if exe is None:
        raise ViewerError(f"no Chromium-family browser found on the PATH; {BROWSER_HINT}")
    html, png = Path(html).resolve(), Path(png).resolve()
    if not html.is_file():
        raise InvalidArgumentError("html", str(html), "an existing HTML file")
    if not (isinstance(attempts, int) and attempts >= 1):
        raise InvalidArgumentError("attempts", attempts, "an integer >= 1")
    png.parent.mkdir(parents=True, exist_ok=True)
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--enable-unsafe-swiftshader",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        f"--window-size={int(width)},{int(height)}",
        f"--virtual-time-budget={int(wait_ms)}",
        f"--screenshot={png}",
    ]
    if offline:
        flags += ["--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>"]
    for _ in range(attempts):
        if png.exists():
            png.unlink()
        result = _run_browser([exe, *flags], html.as_uri(), timeout_s)
        if result is None:  # this attempt hung: try again
            continue
        returncode, output = result
        if not png.is_file():
            raise ViewerError(f"{exe} wrote no screenshot (exit status {returncode}): {output[-2000:]}")
        return png
    raise ViewerError(f"{exe} did not finish within {timeout_s} s in any of {attempts} attempts")


def _run_browser(cmd: list[str], url: str, timeout_s: float) -> tuple[int, str] | None:
    """Run Chromium on ``url`` with a fresh profile: (exit status, output), or ``None`` if it passed ``timeout_s``.

    Chromium runs in its own process group, so a hung attempt is killed together
    with the renderer and GPU processes it started.
    """
    import signal  # noqa: PLC0415
    import subprocess  # noqa: PLC0415
    import tempfile  # noqa: PLC0415

    # The output goes to a file, not a pipe: a child that outlived the kill cannot block reading it.
    with tempfile.TemporaryDirectory(prefix="mm-dyn-chromium-") as profile, tempfile.TemporaryFile("w+") as log:
        proc = subprocess.Popen(
            [*cmd, f"--user-data-dir={profile}", url],
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
            return None
        log.seek(0)
        return proc.returncode, log.read()


def export_html(
    robot,
    trajectory,
    path: str | os.PathLike,
    reference=None,
    *,
    fps: float = 30.0,
) -> Path:
    """Write a self-contained HTML animation of ``trajectory`` (opens offline in a browser).

    Args:
        robot: The :class:`~mm_dyn.MobileManipulator`.
        trajectory: A :class:`~mm_dyn.Trajectory` or any object with ``t`` (N,) [s]
            and ``q`` (N, n) in minimal coordinates; ``None`` writes the robot at
            its neutral configuration.
        path: Output file (``.html``).
        reference: Optional end-effector reference path, (M, 3) or (M, 2) [m].
        fps: Keyframes per second [1/s].

    Returns:
        The written path.
    """
    viewer = Viewer(robot, server=False)
    if trajectory is not None:
        viewer.animate(trajectory, reference=reference, fps=fps)
    elif reference is not None:
        viewer.add_line("reference", _as_points("reference", reference), COLORS["reference"])
    return viewer.save_html(path)


def cli_view(robot, html: str | os.PathLike | None = None, *, serve_seconds: float | None = None) -> int:
    """``mm-dyn view``: write the robot's HTML page, or serve it live until Ctrl-C.

    Args:
        robot: The robot, shown at its neutral configuration q = 0.
        html: Output file; without it a meshcat server is started, its URL printed,
            and the command waits for Ctrl-C (SIGINT) or SIGTERM, and stops the server.
        serve_seconds: Stop serving after this many seconds (``None``: until Ctrl-C).

    Returns:
        The exit status (0).
    """
    if html is not None:
        out = export_html(robot, None, html)
        print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB): {robot.name} at q = 0; open it in a web browser")
        return 0
    import signal  # noqa: PLC0415
    import threading  # noqa: PLC0415

    def terminate(signum, frame):
        raise KeyboardInterrupt  # as Ctrl-C: leave the loop below, so that the meshcat server stops too

    # `kill` (SIGTERM) would otherwise end the process at once and leave the server running (it runs in
    # a session of its own); a signal handler can only be set from the main thread
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, terminate) if main else None
    try:
        with Viewer(robot, server=True) as viewer:
            print(f"meshcat is serving {robot.name} at {viewer.url}", flush=True)
            print("open it in a web browser; press Ctrl-C to stop", flush=True)
            start = time.monotonic()
            try:
                while serve_seconds is None or time.monotonic() - start < serve_seconds:
                    time.sleep(0.2)
            except KeyboardInterrupt:
                print("stopped", file=sys.stderr)
    finally:
        if main:
            signal.signal(signal.SIGTERM, previous)
    return 0


@dataclass(frozen=True)
class Samples:
    """Sampled configurations for :meth:`Viewer.animate` (a plan, a recording).

    Attributes:
        t: Times [s], shape (N,), strictly increasing.
        q: Minimal coordinates, shape (N, n).
    """

    t: np.ndarray
    q: np.ndarray


def trajectory_of(robot, t, q) -> Samples:
    """Check and wrap t (N,) [s] and q (N, n) (minimal coordinates of ``robot``) for :meth:`Viewer.animate`."""
    obj = Samples(np.asarray(t, dtype=float), np.asarray(q, dtype=float))
    _trajectory_arrays(robot, obj)
    return obj
