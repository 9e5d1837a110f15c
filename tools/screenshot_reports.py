"""Screenshots of HTML reports in a headless browser, with a measure of sideways overflow.

``python tools/screenshot_reports.py REPORT.html [...] -o DIR`` opens each report in headless
Chromium at every ``--widths`` (default 390 and 1280 CSS px), saves a full-page PNG
``DIR/<stem>-<width>.png`` and prints, per width:

- the page width against the window's (``scrollWidth > innerWidth`` is the whole page scrolling
  sideways, the defect this checks);
- every element that sticks out to the right of the window outside a scroll container of its
  own (a table wrapped in ``overflow-x: auto`` may be wider than the window: it scrolls alone);
- each figure's drawn width and its scale in CSS px per point of its ``viewBox``, and so the
  smallest figure text on screen: the figures' smallest font size
  (:data:`omnicert.report.figures.SMALLEST_FONT_PT`) times that scale.

The browser is the system's (``apt-get install -y chromium``); nothing is downloaded.  It is
driven over the DevTools protocol on a pipe (standard library only): the command line cannot
make a window narrower than 500 px, the protocol's device-metrics override can.  Below 800 px the
page is laid out as on a phone (``mobile``: the ``viewport`` meta tag applies).  Exit 1 when a
page scrolls sideways or a figure's text is smaller than ``--min-text-px`` at any width.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

#: What the page reports about itself, as JSON text, evaluated once the page has loaded: a
#: function of the device width asked for.  A phone's layout viewport widens to content wider
#: than the device (the page is then zoomed out or scrolls), so the check is against that width.
MEASURE_JS = r"""
(function (width) {
  const doc = document.documentElement;
  function scrolls(el) {
    for (let p = el.parentElement; p; p = p.parentElement) {
      const o = getComputedStyle(p).overflowX;
      if (o === 'auto' || o === 'scroll' || o === 'hidden') return true;
    }
    return false;
  }
  function name(el) {
    let s = el.tagName.toLowerCase();
    if (el.id) s += '#' + el.id;
    if (el.classList.length) s += '.' + Array.from(el.classList).join('.');
    return s;
  }
  const over = [];
  for (const el of document.body.querySelectorAll('*')) {
    if (el.closest('svg') && el.tagName.toLowerCase() !== 'svg') continue;
    const r = el.getBoundingClientRect();
    if (r.width > 0 && r.right > width + 0.5 && !scrolls(el)) {
      over.push({element: name(el), right: Math.round(r.right)});
    }
  }
  const figures = [];
  for (const svg of document.querySelectorAll('figure svg')) {
    const box = svg.viewBox && svg.viewBox.baseVal;
    const r = svg.getBoundingClientRect();
    if (!r.width) continue;  // a layout hidden at this width
    figures.push({
      figure: svg.closest('figure').id,
      layout: svg.closest('[data-layout]') ? svg.closest('[data-layout]').dataset.layout : '',
      width: Math.round(r.width),
      left: Math.round(r.left + window.scrollX), top: Math.round(r.top + window.scrollY),
      height: Math.round(r.height),
      viewbox_width: box ? box.width : null,
      scale: box && box.width ? r.width / box.width : null,
    });
  }
  const scrollers = [];
  for (const el of document.querySelectorAll('.scroll')) {
    scrollers.push({element: name(el.firstElementChild || el),
                    scrolls: el.scrollWidth > el.clientWidth + 0.5});
  }
  return JSON.stringify({
    device_width: width, inner_width: window.innerWidth,
    scroll_width: doc.scrollWidth, scroll_height: doc.scrollHeight,
    overflowing: over, figures: figures, scroll_containers: scrollers,
  });
})
"""

_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--hide-scrollbars",
    "--remote-debugging-pipe",
)


def _chromium(explicit: str | None) -> str:
    for candidate in (explicit, "chromium", "chromium-browser", "google-chrome"):
        if candidate and shutil.which(candidate):
            return str(shutil.which(candidate))
    raise SystemExit(
        "no Chromium found: install it (apt-get install -y chromium) or pass --chromium PATH"
    )


class Browser:
    """Headless Chromium driven over the DevTools protocol on a pipe (fds 3 and 4, stdlib only).

    A window narrower than 500 px cannot be asked for on the command line (the browser widens
    it); the protocol's device-metrics override sets the viewport to any width.
    """

    def __init__(self, executable: str, profile: Path) -> None:
        to_child, self._out = os.pipe()
        self._in, from_child = os.pipe()

        def fds() -> None:  # in the child: its ends of the pipes at fds 3 and 4
            import fcntl

            high = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (to_child, from_child)]
            os.dup2(high[0], 3)
            os.dup2(high[1], 4)

        self._proc = subprocess.Popen(
            [executable, *_FLAGS, f"--user-data-dir={profile}", "about:blank"],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=fds,
            pass_fds=(3, 4),
        )
        os.close(to_child)
        os.close(from_child)
        self._reader = os.fdopen(self._in, "rb")
        self._buffer = b""
        self._next = 0
        self._events: list[dict[str, Any]] = []

    def _message(self) -> dict[str, Any]:
        while b"\0" not in self._buffer:
            chunk = self._reader.read1(1 << 20)
            if not chunk:
                raise SystemExit("chromium closed the DevTools pipe")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return dict(json.loads(raw))

    def call(self, method: str, session: str | None = None, **params: Any) -> dict[str, Any]:
        """Send one command and return its result (events that arrive meanwhile are kept)."""
        self._next += 1
        message: dict[str, Any] = {"id": self._next, "method": method, "params": params}
        if session:
            message["sessionId"] = session
        os.write(self._out, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._message()
            if reply.get("id") == self._next:
                if "error" in reply:
                    raise SystemExit(f"{method}: {reply['error']}")
                return dict(reply.get("result") or {})
            self._events.append(reply)

    def wait_for(self, event: str, session: str, timeout: float = 60.0) -> None:
        """Wait for ``event`` of ``session`` (one already received counts)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            for i, e in enumerate(self._events):
                if e.get("method") == event and e.get("sessionId") == session:
                    del self._events[i]
                    return
            self._events.append(self._message())
        raise SystemExit(f"no {event} within {timeout} s")

    def close(self) -> None:
        """Close the browser and wait for it."""
        try:
            self.call("Browser.close")
        finally:
            self._proc.wait(timeout=30)
            self._reader.close()
            os.close(self._out)


def _png(browser: Browser, session: str, x: float, y: float, w: float, h: float) -> bytes:
    clip = {"x": x, "y": y, "width": w, "height": h, "scale": 1}
    shot = browser.call(
        "Page.captureScreenshot", session, format="png", captureBeyondViewport=True, clip=clip
    )
    return base64.b64decode(shot["data"])


def shoot(
    browser: Browser, page: Path, width: int, out: Path, figures: bool = False
) -> dict[str, Any]:
    """Open ``page`` ``width`` CSS px wide, save a full-page PNG to ``out``; return the measure.

    With ``figures``, each figure is also saved alone, as ``<out stem>-<figure id>.png``.
    """
    target = browser.call("Target.createTarget", url="about:blank")["targetId"]
    session = browser.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
    browser.call(
        "Emulation.setDeviceMetricsOverride",
        session,
        width=width,
        height=900,
        deviceScaleFactor=1,
        mobile=width < 800,
    )
    browser.call("Page.enable", session)
    browser.call("Page.navigate", session, url=page.resolve().as_uri())
    browser.wait_for("Page.loadEventFired", session)
    value = browser.call(
        "Runtime.evaluate", session, expression=f"({MEASURE_JS})({width})", returnByValue=True
    )["result"]["value"]
    m = dict(json.loads(value))
    out.write_bytes(_png(browser, session, 0, 0, max(width, m["scroll_width"]), m["scroll_height"]))
    for fig in m["figures"] if figures else ():
        png = _png(browser, session, fig["left"], fig["top"], fig["width"], fig["height"])
        out.with_name(f"{out.stem}-{fig['figure']}.png").write_bytes(png)
    browser.call("Target.closeTarget", targetId=target)
    return m


def _report(page: Path, width: int, m: dict[str, Any], png: Path, args: Any) -> bool:
    """Print what was measured; True when the page fails (sideways scroll, text too small)."""
    from omnicert.report.figures import SMALLEST_FONT_PT

    sideways = bool(max(m["scroll_width"], m["inner_width"]) > width)
    print(
        f"{page.name} at {width} px: page {m['scroll_width']} x {m['scroll_height']} px, layout "
        f"viewport {m['inner_width']} px"
        + (" -- SCROLLS SIDEWAYS" if sideways else ", no sideways scroll")
        + f"; {png}"
    )
    for el in m["overflowing"][:20]:
        print(f"  sticks out: {el['element']} to x = {el['right']} px")
    for sc in m["scroll_containers"]:
        if sc["scrolls"]:
            print(f"  scrolls inside its own container: {sc['element']}")
    failed = sideways
    for fig in m["figures"]:
        text = SMALLEST_FONT_PT * fig["scale"] if fig["scale"] else None
        small = text is None or text < args.min_text_px
        failed |= small
        print(
            f"  figure {fig['figure']}"
            + (f" ({fig['layout']} layout)" if fig["layout"] else "")
            + f": {fig['width']} px wide"
            + (
                f", smallest text {text:.1f} px" + (" -- TOO SMALL" if small else "")
                if text is not None
                else ", no viewBox -- cannot scale"
            )
        )
    return failed


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pages", nargs="+", type=Path, help="HTML reports")
    parser.add_argument("-o", "--out", type=Path, default=Path("screenshots"), help="PNG folder")
    parser.add_argument("--widths", default="390,1280", help="window widths [CSS px]")
    parser.add_argument("--min-text-px", type=float, default=9.0, help="smallest readable text")
    parser.add_argument("--chromium", help="the browser's executable")
    parser.add_argument(
        "--figures", action="store_true", help="also save each figure alone, to look at closely"
    )
    args = parser.parse_args(argv)
    executable = _chromium(args.chromium)
    args.out.mkdir(parents=True, exist_ok=True)
    widths = [int(w) for w in args.widths.split(",")]
    failed = False
    with tempfile.TemporaryDirectory(prefix="omnicert-shots-") as tmp:
        browser = Browser(executable, Path(tmp))
        try:
            for page in args.pages:
                for width in widths:
                    png = args.out / f"{page.stem}-{width}.png"
                    m = shoot(browser, page, width, png, args.figures)
                    failed |= _report(page, width, m, png, args)
        finally:
            browser.close()
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
