"""The report's own PDF writer: what poppler reads back is the text written and the image's pixels
(PNG data embedded as it is, other PNGs composited on white), right-aligned text ends where asked."""

from __future__ import annotations

import io
import re
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from rocketlin.report.pdfdoc import PdfDocument, _png_image

needs_poppler = pytest.mark.skipif(shutil.which("pdftoppm") is None or shutil.which("pdftotext") is None,
                                   reason="poppler-utils not installed")  # fmt: skip


def _png(img: Image.Image) -> bytes:
    buf = io.BytesIO()
    img.save(buf, format="png", compress_level=1)
    return buf.getvalue()


def _pattern(w=64, h=40) -> np.ndarray:
    """Random colours in 8 × 8 pixel blocks (block centres are free of resampling blur)."""
    rng = np.random.default_rng(7)
    blocks = rng.integers(0, 256, size=(h // 8, w // 8, 3), dtype=np.uint8)
    return np.repeat(np.repeat(blocks, 8, axis=0), 8, axis=1)


def test_rgb_png_data_is_embedded_as_it_is():
    rgb = _pattern()
    png = _png(Image.fromarray(rgb, "RGB"))
    img = _png_image(png)
    assert img.predictor and (img.width, img.height) == (64, 40)
    assert img.data in png  # the IDAT bytes themselves (one chunk here), no re-encoding


@needs_poppler
@pytest.mark.parametrize("mode", ["RGB", "RGBA"])
def test_poppler_reads_back_the_image_pixels(tmp_path, mode):
    rgb = _pattern()
    if mode == "RGB":
        src, want = Image.fromarray(rgb, "RGB"), rgb
    else:  # half-transparent: composited on white
        alpha = np.full(rgb.shape[:2] + (1,), 128, dtype=np.uint8)
        src = Image.fromarray(np.concatenate([rgb, alpha], axis=2), "RGBA")
        want = np.asarray(
            Image.alpha_composite(Image.new("RGBA", src.size, "white"), src).convert("RGB")
        )
    doc = PdfDocument((64, 40))  # one point per pixel
    doc.new_page().image(_png(src), 0, 0, 64, 40)
    doc.save(tmp_path / "i.pdf")
    subprocess.run(["pdftoppm", "-r", "72", "-png", "-singlefile", str(tmp_path / "i.pdf"),
                    str(tmp_path / "i")], check=True)  # fmt: skip
    got = np.asarray(Image.open(tmp_path / "i.png").convert("RGB")).astype(int)
    assert got.shape == want.shape
    centres = (slice(4, None, 8), slice(4, None, 8))
    assert np.abs(got[centres] - want.astype(int)[centres]).max() <= 2


@needs_poppler
def test_text_reads_back_with_its_symbols_and_right_alignment_holds(tmp_path):
    doc = PdfDocument((400, 200))
    page = doc.new_page()
    line = "GM ≥ 6.00 dB at ω = 29.1 rad/s, ζ 0.0047, ∠L −180.0°"
    page.text(20, 150, line, 10)
    page.text(380, 100, "FAIL −12.5 dB", 10, face="bold", colour=(0.8, 0.1, 0.1), align="right")
    page.text(20, 60, "mono 0123", 8, face="mono")
    doc.save(tmp_path / "t.pdf", title="ω test", creator="rocketlin")
    text = subprocess.run(["pdftotext", str(tmp_path / "t.pdf"), "-"], capture_output=True,
                          text=True, check=True).stdout  # fmt: skip
    assert line in text and "FAIL −12.5 dB" in text and "mono 0123" in text
    bbox = subprocess.run(["pdftotext", "-bbox", str(tmp_path / "t.pdf"), "-"], capture_output=True,
                          text=True, check=True).stdout  # fmt: skip
    words = re.findall(
        r'xMin="([\d.]+)" yMin="[\d.]+" xMax="([\d.]+)" yMax="[\d.]+">([^<]*)<', bbox
    )
    x_max = {w: float(b) for a, b, w in words}
    assert abs(x_max["dB"] - 380.0) < 0.5  # the right-aligned line ends at x = 380 pt
    x_min = {w: float(a) for a, b, w in words}
    assert abs(x_min["GM"] - 20.0) < 0.5
    # the measured width is the font's: the line spans what text_width says
    assert abs(x_max["−180.0°"] - 20.0 - page.text_width(line, 10)) < 0.5
