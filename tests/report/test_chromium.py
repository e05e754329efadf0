"""The report in a real browser: headless Chromium renders index.html and a slice page from disk
with no console errors and every image decoded. Screenshots go to /tmp/rocketlin_screens/.

Skipped where Chromium is not installed (Debian package ``chromium``).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
SCREENS = Path("/tmp/rocketlin_screens")

pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="headless Chromium not installed (apt install chromium)"
)

_PROBE = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); }).length;
  document.body.setAttribute('data-images', imgs.length + ':' + bad);
});
</script>"""


def _chromium(url: str, profile: Path, *extra: str) -> subprocess.CompletedProcess:
    args = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars",
            f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000",
            *extra, url]  # fmt: skip
    return subprocess.run(args, capture_output=True, text=True, timeout=180, check=False)


def _console_problems(stderr: str, url: str) -> list[str]:
    """Console messages of the page, failed resource loads and uncaught errors."""
    out = []
    for line in stderr.splitlines():
        if ":CONSOLE" in line or "Uncaught" in line or "Failed to load resource" in line:
            out.append(line)
        elif "Not allowed to load local resource" in line or (url in line and "ERR" in line):
            out.append(line)
    return out


@pytest.mark.parametrize("which", ["index", "slice"])
def test_page_renders_without_console_errors(liftoff_report, tmp_path, which):
    out, files, _ = liftoff_report
    name = (
        "index.html" if which == "index" else next(f for f in files.files if f.startswith("slice_"))
    )
    page = out / name
    url = page.as_uri()
    SCREENS.mkdir(parents=True, exist_ok=True)
    shot = SCREENS / f"{page.stem}.png"
    done = _chromium(url, tmp_path / "profile", f"--screenshot={shot}", "--window-size=1400,2000")
    assert done.returncode == 0, done.stderr[-2000:]
    assert _console_problems(done.stderr, url) == []
    from matplotlib.image import imread

    img = imread(shot)
    assert img.shape[:2] == (2000, 1400) and float(np.std(img[..., :3])) > 0.05  # not a blank page
    # the images decode in the browser: a copy of the page with a probe script reports them
    probe = out / f".probe_{name}"
    probe.write_text(
        page.read_text(encoding="utf-8").replace("</body>", _PROBE + "</body>"), encoding="utf-8"
    )
    try:
        dom = _chromium(probe.as_uri(), tmp_path / "profile2", "--dump-dom")
    finally:
        probe.unlink()
    assert _console_problems(dom.stderr, probe.as_uri()) == []
    m = re.search(r'data-images="(\d+):(\d+)"', dom.stdout)
    assert m is not None, "the page did not finish loading"
    n_img, n_bad = int(m.group(1)), int(m.group(2))
    assert n_img == page.read_text(encoding="utf-8").count("<img ") and n_img >= 4
    assert n_bad == 0
    assert "stability margin report" in dom.stdout or "Classified margins" in dom.stdout
