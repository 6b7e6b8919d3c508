"""Render a report in a real headless browser and check its layout: nothing wider than the page, every image drawn.

:func:`check_report` loads a copy of the HTML in headless Chromium at a given window width
(1400 px by default, a laptop screen) with a short script appended that, once the page has
loaded, measures

* every element whose right edge passes the viewport (an overflowing table or figure), with
  the page's scroll width against its client width;
* every ``<img>``: whether it is complete and decoded (natural width > 0);
* whether the summary box (``id="summary"``) is there;

and writes the result into the DOM, which ``--dump-dom`` returns.  With ``screenshot`` it
also takes a screenshot of the top of the page (title and summary box) at the same width.
The report itself carries no script; only the checked copy does.

The browser is Chromium from the distribution's packages (``apt-get install chromium``, as
``.ci/run`` does); :func:`find_browser` returns None where there is none, and the callers
say so and skip.

Example
-------
>>> r = check_report("results/VV01/report.html",
...                  screenshot="results/VV01/figures/summary.png")   # doctest: +SKIP
>>> r.ok, r.overflowing, r.images_loaded, r.images                     # doctest: +SKIP
(True, [], 16, 16)
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import ConfigError

__all__ = ["BrowserCheck", "find_browser", "check_report", "BROWSERS"]

#: Executable names tried in order.
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
          "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars",
          "--disable-extensions", "--mute-audio")

_PROBE = """
<script>
window.addEventListener("load", function () {
  var vw = document.documentElement.clientWidth, out = [], els = document.body.getElementsByTagName("*");
  for (var i = 0; i < els.length; i++) {
    var e = els[i], r = e.getBoundingClientRect();
    if (r.width > 0 && r.right > vw + 1 && e.id !== "pf-check") {
      out.push({tag: e.tagName.toLowerCase(), id: e.id || "", cls: e.className || "",
                right: Math.round(r.right), width: Math.round(r.width)});
    }
  }
  var imgs = document.images, ok = 0, bad = [];
  for (var j = 0; j < imgs.length; j++) {
    if (imgs[j].complete && imgs[j].naturalWidth > 0) { ok++; } else { bad.push(imgs[j].id || String(j)); }
  }
  var pre = document.createElement("pre");
  pre.id = "pf-check";
  pre.textContent = JSON.stringify({viewport: vw, scroll_width: document.documentElement.scrollWidth,
                                    overflowing: out, images: imgs.length, images_loaded: ok, images_broken: bad,
                                    summary: !!document.getElementById("summary")});
  document.body.appendChild(pre);
});
</script>
"""
_RESULT_RE = re.compile(r'<pre id="pf-check">(.*?)</pre>', re.S)


@dataclass
class BrowserCheck:
    """What the browser measured on one report.

    Attributes
    ----------
    report : str
        The HTML file checked.
    browser : str
        The browser's version line.
    width : int
        Window width, CSS px.
    viewport, scroll_width : int
        The page's client width and scroll width (equal when nothing overflows).
    overflowing : list of dict
        Elements whose right edge passes the viewport (tag, id, class, right, width); nested
        elements of an overflowing one are listed too, outermost first.
    images, images_loaded : int
        ``<img>`` elements, and those decoded with a width.
    images_broken : list of str
        Ids of the others.
    summary : bool
        The summary box is there.
    screenshot : str or None
        The screenshot written, if any.
    """

    report: str
    browser: str
    width: int
    viewport: int
    scroll_width: int
    overflowing: list = field(default_factory=list)
    images: int = 0
    images_loaded: int = 0
    images_broken: list = field(default_factory=list)
    summary: bool = False
    screenshot: str | None = None

    @property
    def ok(self) -> bool:
        """Nothing overflows, every image is drawn and the summary box is there."""
        return (not self.overflowing and self.scroll_width <= self.viewport and self.images_loaded == self.images
                and self.summary)

    def problems(self) -> list[str]:
        """Plain-words list of what fails (empty when :attr:`ok`)."""
        out = []
        if self.overflowing or self.scroll_width > self.viewport:
            first = ", ".join(f"<{e['tag']}{' id=' + e['id'] if e['id'] else ''}> to {e['right']} px"
                              for e in self.overflowing[:3])
            out.append(f"{len(self.overflowing)} element(s) pass the {self.viewport} px page width "
                       f"(scroll width {self.scroll_width} px): {first}")
        if self.images_loaded != self.images:
            out.append(f"{self.images - self.images_loaded} of {self.images} images not drawn: "
                       f"{', '.join(self.images_broken[:5])}")
        if not self.summary:
            out.append("no summary box (id=summary)")
        return out

    def to_json(self) -> dict:
        """The fields with ``ok`` and ``problems``, as ``report_check.json`` holds them."""
        return {**asdict(self), "ok": self.ok, "problems": self.problems()}


def find_browser() -> str | None:
    """Path of a headless-capable Chromium, or None."""
    for name in BROWSERS:
        exe = shutil.which(name)
        if exe:
            return exe
    return None


def _run(exe: str, args: list, profile: str, timeout: float) -> subprocess.CompletedProcess:
    try:
        return subprocess.run([exe, *_FLAGS, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                              timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        raise ConfigError(f"the browser ({exe}) did not finish within {timeout:g} s") from None
    except OSError as e:
        raise ConfigError(f"the browser ({exe}) cannot be run: {e}") from None


def check_report(html_path, *, width: int = 1400, screenshot=None, screenshot_height: int = 1100,
                 browser: str | None = None, timeout: float = 120.0) -> BrowserCheck:
    """Render a report in headless Chromium and measure its layout (module docstring).

    Parameters
    ----------
    html_path : path-like
        The report (left unchanged: a copy with the probe script is rendered).
    width : int
        Window width, CSS px.
    screenshot : path-like or None
        PNG of the top of the page (title and summary box) to write.
    screenshot_height : int
        Height of that screenshot, px.
    browser : str or None
        Browser executable (default :func:`find_browser`).
    timeout : float
        Seconds allowed for each browser run.

    Returns
    -------
    BrowserCheck

    Raises
    ------
    ConfigError
        No browser, a report that does not exist, or a browser that fails or returns no result
        (its stderr's last line is quoted).
    """
    html_path = Path(html_path)
    if not html_path.is_file():
        raise ConfigError(f"{html_path}: report not found")
    exe = browser or find_browser()
    if exe is None:
        raise ConfigError(f"no headless browser found (tried {', '.join(BROWSERS)}; apt-get install chromium)")
    text = html_path.read_text(encoding="utf-8")
    if "</body>" not in text:
        raise ConfigError(f"{html_path}: no </body> tag: not a complete HTML document")
    with tempfile.TemporaryDirectory(prefix="postflight-browser-") as tmp:
        probe = Path(tmp) / html_path.name
        probe.write_text(text.replace("</body>", _PROBE + "</body>", 1), encoding="utf-8")
        profile = str(Path(tmp) / "profile")
        version = _run(exe, ["--version"], profile, timeout).stdout.strip() or exe
        r = _run(exe, [f"--window-size={width},1000", "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                 profile, timeout)
        m = _RESULT_RE.search(r.stdout)
        if m is None:
            last = (r.stderr.strip().splitlines() or ["no output"])[-1]
            raise ConfigError(f"{html_path}: the browser ({exe}) returned no layout result (exit {r.returncode}): "
                              f"{last}")
        res = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<")
                         .replace("&gt;", ">"))
        shot = None
        if screenshot is not None:
            shot = Path(screenshot)
            shot.parent.mkdir(parents=True, exist_ok=True)
            shot.unlink(missing_ok=True)  # a screenshot left by an earlier run must not pass for this one
            # the report without the probe: the screenshot shows exactly the file
            s = _run(exe, [f"--window-size={width},{screenshot_height}", f"--screenshot={shot.resolve()}",
                           html_path.resolve().as_uri()], profile, timeout)
            if not shot.is_file():
                last = (s.stderr.strip().splitlines() or ["no output"])[-1]
                raise ConfigError(f"{html_path}: the browser wrote no screenshot {shot} (exit {s.returncode}): {last}")
    return BrowserCheck(report=str(html_path), browser=version, width=width, viewport=int(res["viewport"]),
                        scroll_width=int(res["scroll_width"]), overflowing=res["overflowing"],
                        images=int(res["images"]), images_loaded=int(res["images_loaded"]),
                        images_broken=list(res["images_broken"]), summary=bool(res["summary"]),
                        screenshot=str(shot) if shot is not None else None)
