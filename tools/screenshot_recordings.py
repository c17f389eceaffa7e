"""Pictures of what a person sees: each kind of recording opened in Rerun's web viewer, under headless
Chromium, saved as PNG (docs/screenshots/).

    python tools/screenshot_recordings.py                       # artifacts/ -> docs/screenshots/
    python tools/screenshot_recordings.py --files a.rrd b.rrd --out /tmp/shots   # any recordings

Without ``--files`` it makes the recordings as a caller would: starts the service on the given artifacts
(loopback, a free port), calls Adjust (reacher and nav2d), Describe and Extrapolate with ``record`` on the
CLI's built-in examples, copies each file back with FetchRecording, writes beside each picture the text the
CLI prints for that very call (``NAME.txt``: the numbers a user's run shows), records a three-turn
conversation (each turn an Adjust of the last one's answer, executed; ``Recorder.conversation`` on the
answers) and takes the run's training recording (``ARTIFACTS/reacher/training.rrd``). ``live-reacher``
is a live session: a ``rerun --serve-web`` viewer opened first, then ``cli.py adjust --connect`` streams
the call into it.
Each file is served by ``rerun --web-viewer`` on loopback and opened by Chromium (Debian's ``chromium``:
``apt-get install -y chromium``), which renders WebGL in software with ``--use-angle=swiftshader
--enable-unsafe-swiftshader``. A picture is taken once two captures a few seconds apart are the same and
not blank (software rendering takes from about 10 to 60 s). The recordings' blueprints hide the viewer's
top bar, so the "software rasterizer" banner of a GPU-less machine is not in the pictures.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from dataclasses import dataclass
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make the repository importable
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from tools.server_process import ROOT, ServerProcess, free_port

WINDOW = (1600, 1000)
"""The browser's viewport, CSS pixels: a laptop screen."""
CALL_TIMEOUT_S = 240.0
"""Longest wait for one DevTools answer (a capture renders a frame in software)."""
BROWSER_ATTEMPTS = 3
"""Browsers started for one picture at most."""
CONVERSATION = ("reach higher", "move right", "move a bit to the left")
"""The asks of the conversation pictured: each turn adjusts the last one's answer."""


@dataclass(frozen=True)
class Shot:
    # the picture's file
    path: Path
    # seconds from opening the page to a stable picture
    seconds: float
    # distinct colours in the picture: a blank or half-loaded page has a handful
    colours: int
    # False when no two captures agreed before the time ran out
    stable: bool


def chromium() -> str | None:
    """The Chromium executable, or None when it is not installed."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


def rerun_cli() -> str:
    exe = Path(sys.executable).with_name("rerun")
    return str(exe) if exe.is_file() else (shutil.which("rerun") or "rerun")


def _start(args: list[str], log) -> subprocess.Popen:
    """A child in its own process group: ``rerun`` is a launcher whose viewer is a grandchild, and Chromium
    runs a dozen helpers; :func:`_stop` ends them all."""
    return subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                            start_new_session=True)


def _stop(proc: subprocess.Popen) -> None:
    for sig, wait in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(wait)
        except subprocess.TimeoutExpired:
            continue
        # the leader is gone; its group may not be yet
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        break


def _wait_port(port: int, timeout: float, proc: subprocess.Popen) -> None:
    import socket

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"{proc.args[0]} exited with status {proc.returncode} before listening on {port}")
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise RuntimeError(f"nothing listens on 127.0.0.1:{port} after {timeout:.0f} s")


class WebViewer:
    """``rerun --web-viewer FILE`` on loopback ports; :attr:`url` opens the file in the viewer."""

    def __init__(self, rrd: Path, log: Path):
        self.grpc_port, self.web_port = free_port(), free_port()
        self._log = log.open("w")
        self.proc = _start([rerun_cli(), "--web-viewer", "--bind", "127.0.0.1", "--port", str(self.grpc_port),
                            "--web-viewer-port", str(self.web_port), str(rrd)], self._log)
        try:
            _wait_port(self.web_port, 30, self.proc)
            _wait_port(self.grpc_port, 30, self.proc)
        except BaseException:
            self.close()
            raise

    @property
    def url(self) -> str:
        source = urllib.parse.quote(f"rerun+http://127.0.0.1:{self.grpc_port}/proxy", safe="")
        return f"http://127.0.0.1:{self.web_port}/?url={source}"

    def close(self) -> None:
        _stop(self.proc)
        self._log.close()

    def __enter__(self) -> "WebViewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Browser:
    """Headless Chromium driven over the DevTools protocol (one page, reused for every picture)."""

    def __init__(self, executable: str, workdir: Path):
        from websockets.sync.client import connect

        port = free_port()
        self._log = (workdir / "chromium.log").open("w")
        self.proc = _start(
            [executable, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--hide-scrollbars", "--no-first-run", "--mute-audio", f"--window-size={WINDOW[0]},{WINDOW[1]}",
             f"--user-data-dir={workdir / 'chromium-profile'}", f"--remote-debugging-port={port}",
             "--remote-allow-origins=*", "about:blank"], self._log)
        self._stack = contextlib.ExitStack()
        try:
            self._ws = self._stack.enter_context(connect(self._page(port), max_size=None, open_timeout=30))
        except BaseException:
            self.close()
            raise
        self._id = 0
        self.call("Emulation.setDeviceMetricsOverride", width=WINDOW[0], height=WINDOW[1], deviceScaleFactor=1,
                  mobile=False)

    def _page(self, port: int, timeout: float = 30.0) -> str:
        deadline = time.monotonic() + timeout
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json", timeout=2) as r:
                    pages = [t for t in json.load(r) if t.get("type") == "page"]
                if pages:
                    return pages[0]["webSocketDebuggerUrl"]
            except OSError:
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"chromium gave no DevTools page on port {port} (log: {self._log.name})")
            time.sleep(0.2)

    def call(self, method: str, **params) -> dict:
        self._id += 1
        self._ws.send(json.dumps({"id": self._id, "method": method, "params": params}))
        while True:
            # a software-rendered frame of a busy page on a loaded 2-core machine took over a minute
            message = json.loads(self._ws.recv(timeout=CALL_TIMEOUT_S))
            if message.get("id") == self._id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})

    def capture(self) -> bytes:
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def shoot(self, url: str, path: Path, min_wait: float = 8.0, max_wait: float = 120.0,
              every: float = 4.0, attempts: int = 3) -> Shot:
        """Open ``url``; save the first picture that is not blank and equals the one before it, opening the
        page again when the recording was never drawn (a loaded machine's viewer sometimes stays on its
        welcome page)."""
        for _ in range(attempts):
            self.call("Page.navigate", url=url)
            shot = self.wait_stable(path, min_wait, max_wait, every)
            # drawn but still changing (a loaded machine's frames): kept, and reported as not stable
            if shot.stable or (shot.colours > 64 and not top_bar(path.read_bytes())):
                return shot
        return shot

    def wait_stable(self, path: Path, min_wait: float = 8.0, max_wait: float = 120.0, every: float = 4.0) -> Shot:
        """Save the first picture of the open page that is not blank and equals the one before it."""
        start = time.monotonic()
        time.sleep(min_wait)
        previous, png, stable = None, b"", False
        while time.monotonic() - start < max_wait:
            png = self.capture()
            if png == previous and colours(png) > 64 and not top_bar(png):
                stable = True
                break
            previous = png
            time.sleep(every)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(png)
        return Shot(path, round(time.monotonic() - start, 1), colours(png), stable)

    def close(self) -> None:
        try:
            self._stack.close()
        finally:
            _stop(self.proc)
            self._log.close()


def pixels(png: bytes) -> np.ndarray:
    """(H, W, 3) uint8 of a PNG."""
    import imageio.v3 as iio

    return np.asarray(iio.imread(io.BytesIO(png)))[..., :3]


BANNER = (255, 122, 12)
"""The orange of the viewer's "software rasterizer" banner, in its top bar."""


def top_bar(png: bytes) -> bool:
    """Whether the viewer's top bar shows: the recordings' blueprints hide it, so a picture with it is of
    the welcome page or of a recording whose layout has not arrived yet."""
    top = pixels(png)[:40].astype(np.int16)
    return int((np.abs(top - np.asarray(BANNER, np.int16)).max(axis=-1) <= 20).sum()) > 10


def colours(png: bytes) -> int:
    """Distinct colours of a picture (a blank page has one, a loading one a few)."""
    p = pixels(png).reshape(-1, 3)
    return len(np.unique(p[:: max(1, len(p) // 200_000)], axis=0))


def share_near(png: bytes, rgb, tolerance: int = 30) -> float:
    """Share of the picture's pixels within ``tolerance`` (per channel) of the colour ``rgb``."""
    p = pixels(png).astype(np.int16)
    return float((np.abs(p - np.asarray(rgb[:3], np.int16)).max(axis=-1) <= tolerance).mean())


def make_recordings(artifacts: Path, workdir: Path, training: Path | None = None) -> dict[str, Path]:
    """{name: .rrd} of every kind, made through the service as a caller makes them and fetched back (with
    ``NAME.txt``: what the CLI prints for the call), a conversation, and the training recording
    (``training``; default: the one beside the reacher model)."""
    from clients import summary
    from clients.client import NudgeClient
    from clients.examples import example_trajectory

    before, after = example_trajectory("reacher"), example_trajectory("reacher", "after")
    nav = example_trajectory("nav2d")
    calls = {
        "adjust-reacher": (lambda c: c.adjust(before, "reach higher", verify=True, record=True),
                           lambda r: summary.adjust_text(r, before)),
        "adjust-nav2d": (lambda c: c.adjust(nav, "move 7 right and 3 down", domain="nav2d", verify=True, record=True),
                         lambda r: summary.adjust_text(r, nav)),
        "describe-reacher": (lambda c: c.describe(before, after, record=True), summary.describe_text),
        "extrapolate-reacher": (lambda c: c.extrapolate(before, "move right", lambdas=[0, 1, 2, 3, 4], verify=True,
                                                        record=True),
                                lambda r: summary.extrapolate_text(r, before)),
    }
    files = {}
    with ServerProcess(artifacts, workdir / "server-recordings") as server, NudgeClient(server.target, timeout=60) as c:
        for name, (make, text) in calls.items():
            files[name] = workdir / f"{name}.rrd"
            r = make(c)
            c.fetch_recording(r.recording, files[name])
            files[name].with_suffix(".txt").write_text(text(r) + "\n")
        files["conversation-reacher"] = conversation(c, Path(artifacts), workdir)
    training = Path(training or Path(artifacts) / "reacher" / "training.rrd")
    if training.is_file():
        files["training-reacher"] = Path(shutil.copyfile(training, workdir / "training-reacher.rrd"))
    return files


def conversation(c, artifacts: Path, workdir: Path) -> Path:
    """A conversation of :data:`CONVERSATION`'s turns on the reacher's example, each turn verified (its
    executed states drawn), recorded with the service's Recorder and the model's embedding context."""
    from clients.examples import example_trajectory
    from nudge import manifest as mf
    from service.recording.context import EmbeddingContext
    from service.recording.recorder import Recorder

    current = original = example_trajectory("reacher")
    turns, lines = [], []
    for k, ask in enumerate(CONVERSATION, start=1):
        r = c.adjust(current, ask, verify=True)
        v = r.verification
        turns.append((f"turn {k}", ask, v.realized, v.summary))
        lines.append(f"turn {k}: {ask!r}: {turns[-1][3]}")
        current = v.realized
    directory = artifacts / "reacher"
    ctx = EmbeddingContext.from_artifacts(mf.load(directory), directory)
    recorder = Recorder(workdir / "conversation", {"reacher": ctx})
    try:
        path = Path(shutil.copyfile(recorder.conversation(domain="reacher", original=original, turns=turns),
                                    workdir / "conversation-reacher.rrd"))
    finally:
        recorder.close()
    path.with_suffix(".txt").write_text("\n".join(lines) + "\n")
    return path


def live(artifacts: Path, out: Path, workdir: Path, max_wait: float) -> Shot:
    """A live session: ``rerun --serve-web`` listening first, its page open in Chromium, then a
    ``cli.py adjust --connect`` call streams its recording into it; the picture is that page."""
    from clients.cli import main as cli

    grpc_port, web_port = free_port(), free_port()
    log = (workdir / "viewer-live.log").open("w")
    viewer = _start([rerun_cli(), "--serve-web", "--bind", "127.0.0.1", "--port", str(grpc_port),
                     "--web-viewer-port", str(web_port)], log)
    browser = None
    try:
        _wait_port(web_port, 30, viewer)
        _wait_port(grpc_port, 30, viewer)
        browser = Browser(chromium(), workdir)
        source = urllib.parse.quote(f"rerun+http://127.0.0.1:{grpc_port}/proxy", safe="")
        browser.call("Page.navigate", url=f"http://127.0.0.1:{web_port}/?url={source}")
        time.sleep(8)  # the viewer is up and waiting before the call is made
        with ServerProcess(artifacts, workdir / "live-recordings") as server:
            status = cli(["adjust", "--feedback", "reach higher", "--target", server.target,
                          "--connect", f"rerun+http://127.0.0.1:{grpc_port}/proxy"])
        if status != 0:
            raise RuntimeError(f"cli.py adjust --connect exited with {status}")
        return browser.wait_stable(out / "live-reacher.png", max_wait=max_wait)
    finally:
        if browser is not None:
            browser.close()
        _stop(viewer)
        log.close()


def screenshot(files: dict[str, Path], out: Path, workdir: Path, max_wait: float = 120.0) -> list[Shot]:
    exe = chromium()
    if exe is None:
        raise RuntimeError("no chromium on PATH; install Debian's: apt-get update && apt-get install -y chromium")
    shots = []
    for name, rrd in files.items():
        # a browser per picture, and a fresh one when its page goes: under software rendering a page
        # drawing a big recording sometimes detached ("Not attached to an active page")
        for attempt in range(BROWSER_ATTEMPTS):
            browser = Browser(exe, workdir)
            try:
                with WebViewer(rrd, workdir / f"viewer-{name}.log") as viewer:
                    shots.append(browser.shoot(viewer.url, out / f"{name}.png", max_wait=max_wait))
                break
            except RuntimeError as e:
                if "Not attached" not in str(e) or attempt == BROWSER_ATTEMPTS - 1:
                    raise
            finally:
                browser.close()
    return shots


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--artifacts", type=Path, default=ROOT / "artifacts", help="the models to record with")
    p.add_argument("--files", type=Path, nargs="*", help="screenshot these .rrd files instead")
    p.add_argument("--training", type=Path, help="the training recording (default: ARTIFACTS/reacher/training.rrd)")
    p.add_argument("--only", nargs="*", help="only these pictures (names such as adjust-reacher, training-reacher)")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "screenshots", help="where the PNGs go")
    p.add_argument("--max-wait", type=float, default=120.0, help="seconds per picture at most")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="nudge-shots-") as tmp:
        workdir = Path(tmp)
        files = {f.stem: f for f in a.files} if a.files else make_recordings(a.artifacts, workdir, a.training)
        files = {k: v for k, v in files.items() if not a.only or k in a.only}
        shots = screenshot(files, a.out, workdir, a.max_wait)
        for name, f in files.items():
            if f.with_suffix(".txt").is_file():
                shutil.copyfile(f.with_suffix(".txt"), a.out / f"{name}.txt")
        if not a.files and (not a.only or "live-reacher" in a.only):
            shots.append(live(a.artifacts, a.out, workdir, a.max_wait))
    for s in shots:
        print(f"{s.path}  {s.seconds:6.1f} s  {s.colours:6d} colours  {'stable' if s.stable else 'NOT STABLE'}")
    return 0 if all(s.stable for s in shots) else 1


if __name__ == "__main__":
    sys.exit(main())
