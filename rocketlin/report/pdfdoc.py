"""A small PDF writer for the report: pages of text, rules and embedded PNG images.

``report.pdf`` holds tables (text) and charts that are already rendered as PNG images (the same
images the HTML pages embed). Drawing those pages through matplotlib's PDF backend cost more than
a third of the report's time (a figure, an Axes and text layout per page, each image decoded and
compressed again); this writer does only what the pages need:

- **Images**: an 8-bit RGB PNG (what :mod:`rocketlin.report.render` writes) is embedded as it is,
  its compressed data copied into the PDF (the PNG row filters are PDF's ``/Predictor 15``): no
  decoding, no re-compression. Any other PNG (alpha, palette, 16-bit, interlaced) is decoded once
  with Pillow and stored as compressed RGB.
- **Text**: the DejaVu Sans faces shipped with matplotlib (the charts' font), embedded as Type 3
  fonts of the glyphs used only (their outlines read with matplotlib's FreeType wrapper), with a
  ``/ToUnicode`` map so the text can be searched and copied. Widths come from the font, so right
  aligned columns line up and :meth:`PdfPage.text_width` measures exactly.
- **Rules**: straight lines.

Coordinates are PDF points (1/72 in) from the page's lower-left corner.
"""

from __future__ import annotations

import datetime as _dt
import os
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["PdfDocument", "PdfPage", "FACES"]

FACES: dict[str, str] = {
    "regular": "DejaVuSans.ttf",
    "bold": "DejaVuSans-Bold.ttf",
    "mono": "DejaVuSansMono.ttf",
}
"""Font faces by name: file names in matplotlib's font folder."""

_EM = 1000.0  # glyph space units per em (the Type 3 FontMatrix is 1/1000)
_MAX_CODES = 255  # single-byte codes 1..255 per face


def _pdf_string(text: str) -> bytes:
    """A PDF literal string (metadata): UTF-16BE with BOM when not plain ASCII."""
    if all(32 <= ord(c) < 127 for c in text):
        esc = text.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)")
        return f"({esc})".encode("ascii")
    return b"<feff" + text.encode("utf-16-be").hex().encode("ascii") + b">"


def _num(x: float) -> str:
    s = f"{x:.3f}".rstrip("0").rstrip(".")
    return "0" if s in ("", "-0") else s


class _Face:
    """One font face: glyph codes assigned on first use, outlines read when the file is written."""

    def __init__(self, name: str, path: str) -> None:
        from matplotlib.ft2font import FT2Font

        self.name = name
        self.font = FT2Font(path)
        self.font.set_size(_EM, 72)  # 1 px = 1/1000 em
        self.codes: dict[str, int] = {}
        self.widths: dict[str, float] = {}
        self.postscript_name = self.font.postscript_name
        upm = float(self.font.units_per_EM)
        self.ascent = self.font.ascender * _EM / upm
        self.descent = self.font.descender * _EM / upm

    def width(self, ch: str) -> float:
        """Advance width of ``ch``, 1/1000 em."""
        w = self.widths.get(ch)
        if w is None:
            from matplotlib.ft2font import LoadFlags

            try:
                g = self.font.load_char(ord(ch), flags=LoadFlags.NO_HINTING)
                w = g.linearHoriAdvance / 65536.0
            except (RuntimeError, ValueError, OverflowError):
                w = 0.0
            self.widths[ch] = w
        return w

    def encode(self, text: str) -> bytes:
        """Single-byte codes of ``text`` (a character beyond the face's 255 codes reads '?')."""
        out = bytearray()
        for ch in text:
            code = self.codes.get(ch)
            if code is None:
                if len(self.codes) >= _MAX_CODES:
                    code = self.codes.get("?") or 1
                else:
                    code = len(self.codes) + 1
                    self.codes[ch] = code
                    self.width(ch)
            out.append(code)
        return bytes(out)

    def glyph_program(self, ch: str) -> bytes:
        """The Type 3 glyph procedure of ``ch``: its outline, filled (colour from the text)."""
        from matplotlib.ft2font import LoadFlags

        try:
            g = self.font.load_char(ord(ch), flags=LoadFlags.NO_HINTING)
        except (RuntimeError, ValueError, OverflowError):
            return f"{_num(self.width(ch))} 0 0 0 0 0 d1\n".encode("ascii")
        verts, codes = self.font.get_path()
        x0, y0, x1, y1 = (v / 64.0 for v in g.bbox)
        ops = [f"{_num(self.width(ch))} 0 {_num(x0)} {_num(y0)} {_num(x1)} {_num(y1)} d1"]
        cur = (0.0, 0.0)
        start = (0.0, 0.0)
        i, n = 0, len(codes)
        while i < n:
            c = int(codes[i])
            x, y = float(verts[i][0]), float(verts[i][1])
            if c == 1:  # MOVETO
                ops.append(f"{_num(x)} {_num(y)} m")
                cur = start = (x, y)
                i += 1
            elif c == 2:  # LINETO
                ops.append(f"{_num(x)} {_num(y)} l")
                cur = (x, y)
                i += 1
            elif c == 3:  # CURVE3: control, end -> one cubic
                qx, qy = x, y
                ex, ey = float(verts[i + 1][0]), float(verts[i + 1][1])
                c1 = (cur[0] + 2 / 3 * (qx - cur[0]), cur[1] + 2 / 3 * (qy - cur[1]))
                c2 = (ex + 2 / 3 * (qx - ex), ey + 2 / 3 * (qy - ey))
                ops.append(f"{_num(c1[0])} {_num(c1[1])} {_num(c2[0])} {_num(c2[1])} "
                           f"{_num(ex)} {_num(ey)} c")  # fmt: skip
                cur = (ex, ey)
                i += 2
            elif c == 4:  # CURVE4: two controls, end
                (ax_, ay), (bx, by), (ex, ey) = (tuple(map(float, verts[i + k])) for k in range(3))
                ops.append(f"{_num(ax_)} {_num(ay)} {_num(bx)} {_num(by)} {_num(ex)} {_num(ey)} c")
                cur = (ex, ey)
                i += 3
            else:  # CLOSEPOLY
                ops.append("h")
                cur = start
                i += 1
        ops.append("f")
        return ("\n".join(ops) + "\n").encode("ascii")


@dataclass
class _Image:
    width: int
    height: int
    data: bytes
    predictor: bool  # PNG-filtered rows (DecodeParms Predictor 15)


def _png_image(png: bytes) -> _Image:
    """An image XObject's data from PNG bytes (module docstring)."""
    if png[:8] == b"\x89PNG\r\n\x1a\n":
        pos, idat, header = 8, [], None
        while pos + 8 <= len(png):
            (length,) = struct.unpack(">I", png[pos : pos + 4])
            kind = png[pos + 4 : pos + 8]
            body = png[pos + 8 : pos + 8 + length]
            if kind == b"IHDR":
                header = struct.unpack(">IIBBBBB", body)
            elif kind == b"IDAT":
                idat.append(body)
            elif kind == b"IEND":
                break
            pos += 12 + length
        if header is not None:
            w, h, depth, colour, _comp, _filt, interlace = header
            if depth == 8 and colour == 2 and interlace == 0 and idat:
                return _Image(w, h, b"".join(idat), True)
    import io

    from PIL import Image

    img = Image.open(io.BytesIO(png))
    if img.mode in ("RGBA", "LA", "P", "PA"):
        img = img.convert("RGBA")
        white = Image.new("RGBA", img.size, (255, 255, 255, 255))
        img = Image.alpha_composite(white, img)
    img = img.convert("RGB")
    return _Image(img.width, img.height, zlib.compress(img.tobytes(), 1), False)


@dataclass
class PdfPage:
    """One page: drawing operations in PDF points (origin lower left)."""

    doc: PdfDocument
    ops: list[str] = field(default_factory=list)
    fonts: set = field(default_factory=set)
    images: set = field(default_factory=set)

    def text_width(self, text: str, size: float, face: str = "regular") -> float:
        """Width of ``text`` in points at ``size`` pt."""
        f = self.doc.face(face)
        return sum(f.width(ch) for ch in text) * size / _EM

    def ascent(self, size: float, face: str = "regular") -> float:
        """Height of the face's ascender above the baseline, points."""
        return self.doc.face(face).ascent * size / _EM

    def text(self, x: float, y: float, text: str, size: float, *, face: str = "regular",
             colour: tuple[float, float, float] = (0.0, 0.0, 0.0), align: str = "left") -> None:  # fmt: skip
        """One line of text, its baseline at ``y``; ``align`` 'left', 'right' or 'center' at x."""
        if not text:
            return
        if align != "left":
            w = self.text_width(text, size, face)
            x -= w if align == "right" else w / 2
        f = self.doc.face(face)
        idx = self.doc.face_index(face)
        self.fonts.add(idx)
        code = f.encode(text).hex()
        r, g, b = colour
        self.ops.append(f"BT /F{idx} {_num(size)} Tf {_num(r)} {_num(g)} {_num(b)} rg "
                        f"{_num(x)} {_num(y)} Td <{code}> Tj ET")  # fmt: skip

    def line(self, x0: float, y0: float, x1: float, y1: float, *, width: float = 0.5,
             grey: float = 0.55) -> None:  # fmt: skip
        """A straight line (a table rule)."""
        self.ops.append(f"q {_num(grey)} G {_num(width)} w {_num(x0)} {_num(y0)} m "
                        f"{_num(x1)} {_num(y1)} l S Q")  # fmt: skip

    def image(self, png: bytes, x: float, y: float, w: float, h: float) -> None:
        """A PNG image filling the box with lower-left corner (x, y), size w × h points."""
        idx = self.doc.add_image(png)
        self.images.add(idx)
        self.ops.append(f"q {_num(w)} 0 0 {_num(h)} {_num(x)} {_num(y)} cm /Im{idx} Do Q")


class PdfDocument:
    """Pages of one size, written by :meth:`save`.

    Parameters
    ----------
    size : (float, float)
        Page width and height, points.
    """

    def __init__(self, size: tuple[float, float]) -> None:
        self.size = (float(size[0]), float(size[1]))
        self.pages: list[PdfPage] = []
        self._faces: dict[str, _Face] = {}
        self._face_order: list[str] = []
        self._images: list[_Image] = []

    def face(self, name: str) -> _Face:
        """The face ``name`` of :data:`FACES`, loaded on first use."""
        f = self._faces.get(name)
        if f is None:
            import matplotlib

            path = os.path.join(matplotlib.get_data_path(), "fonts", "ttf", FACES[name])
            f = self._faces[name] = _Face(name, path)
            self._face_order.append(name)
        return f

    def face_index(self, name: str) -> int:
        self.face(name)
        return self._face_order.index(name) + 1

    def add_image(self, png: bytes) -> int:
        """Register an image; returns its index."""
        self._images.append(_png_image(png))
        return len(self._images)

    def image_size(self, png: bytes) -> tuple[int, int]:
        """Pixel width and height of PNG bytes (from its header)."""
        if png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR":
            return struct.unpack(">II", png[16:24])
        img = _png_image(png)
        return img.width, img.height

    def new_page(self) -> PdfPage:
        """Append an empty page and return it."""
        page = PdfPage(self)
        self.pages.append(page)
        return page

    def save(self, path: str | os.PathLike, *, title: str = "", creator: str = "") -> None:
        """Write the document to ``path``."""
        objects: list[bytes | None] = [None]  # 1-based object numbers

        def reserve() -> int:
            objects.append(None)
            return len(objects) - 1

        def put(num: int, body: bytes) -> None:
            objects[num] = body

        def stream(head: str, data: bytes, compress: bool = True) -> bytes:
            if compress:
                data = zlib.compress(data, 6)
                head += " /Filter /FlateDecode"
            return f"<< {head} /Length {len(data)} >>\nstream\n".encode() + data + b"\nendstream"

        catalog, pages_num = reserve(), reserve()
        font_nums = {name: reserve() for name in self._face_order}
        image_nums = [reserve() for _ in self._images]
        page_nums = []
        for page in self.pages:
            content = reserve()
            num = reserve()
            page_nums.append(num)
            fonts = " ".join(f"/F{i} {font_nums[self._face_order[i - 1]]} 0 R"
                             for i in sorted(page.fonts))  # fmt: skip
            images = " ".join(f"/Im{i} {image_nums[i - 1]} 0 R" for i in sorted(page.images))
            res = f"/Font << {fonts} >> " if fonts else ""
            res += f"/XObject << {images} >>" if images else ""
            w, h = self.size
            put(num, (f"<< /Type /Page /Parent {pages_num} 0 R /MediaBox [0 0 {_num(w)} {_num(h)}]"
                      f" /Resources << {res} >> /Contents {content} 0 R >>").encode())  # fmt: skip
            put(content, stream("", "\n".join(page.ops).encode("ascii")))
        for num, img in zip(image_nums, self._images, strict=True):
            head = (f"/Type /XObject /Subtype /Image /Width {img.width} /Height {img.height}"
                    " /ColorSpace /DeviceRGB /BitsPerComponent 8 /Filter /FlateDecode")  # fmt: skip
            if img.predictor:
                head += (f" /DecodeParms << /Predictor 15 /Colors 3 /BitsPerComponent 8"
                         f" /Columns {img.width} >>")  # fmt: skip
            put(num, stream(head, img.data, compress=False))
        for name, num in font_nums.items():
            self._put_font(self._faces[name], num, reserve, put, stream)
        kids = " ".join(f"{n} 0 R" for n in page_nums)
        put(pages_num, f"<< /Type /Pages /Kids [{kids}] /Count {len(page_nums)} >>".encode())
        put(catalog, f"<< /Type /Catalog /Pages {pages_num} 0 R >>".encode())
        info = reserve()
        now = _dt.datetime.now(_dt.UTC).strftime("D:%Y%m%d%H%M%SZ")
        put(info, b"<< /Title " + _pdf_string(title) + b" /Creator " + _pdf_string(creator)
            + b" /Producer " + _pdf_string(creator) + b" /CreationDate " + _pdf_string(now)
            + b" >>")  # fmt: skip

        out = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n")
        offsets = [0] * len(objects)
        for num in range(1, len(objects)):
            offsets[num] = len(out)
            out += f"{num} 0 obj\n".encode() + objects[num] + b"\nendobj\n"
        xref = len(out)
        out += f"xref\n0 {len(objects)}\n0000000000 65535 f \n".encode()
        out += b"".join(f"{o:010d} 00000 n \n".encode() for o in offsets[1:])
        out += (f"trailer\n<< /Size {len(objects)} /Root {catalog} 0 R /Info {info} 0 R >>\n"
                f"startxref\n{xref}\n%%EOF\n").encode()  # fmt: skip
        Path(path).write_bytes(bytes(out))

    @staticmethod
    def _put_font(face: _Face, num: int, reserve, put, stream) -> None:
        chars = sorted(face.codes, key=face.codes.get)
        procs = {}
        for ch in chars:
            p = reserve()
            put(p, stream("", face.glyph_program(ch)))
            procs[face.codes[ch]] = p
        n = len(chars)
        names = " ".join(f"/g{face.codes[ch]}" for ch in chars)
        charprocs = " ".join(f"/g{code} {p} 0 R" for code, p in procs.items())
        widths = " ".join(_num(face.width(ch)) for ch in chars)
        cmap_lines = "\n".join(
            f"<{face.codes[ch]:02x}> <{ch.encode('utf-16-be').hex()}>" for ch in chars
        )
        cmap = (
            "/CIDInit /ProcSet findresource begin\n12 dict begin\nbegincmap\n"
            "/CIDSystemInfo << /Registry (Adobe) /Ordering (UCS) /Supplement 0 >> def\n"
            "/CMapName /Adobe-Identity-UCS def\n/CMapType 2 def\n"
            "1 begincodespacerange\n<01> <ff>\nendcodespacerange\n"
            + "".join(
                f"{len(block)} beginbfchar\n" + "\n".join(block) + "\nendbfchar\n"
                for block in (cmap_lines.split("\n")[k : k + 100] for k in range(0, max(n, 1), 100))
                if block and block[0]
            )
            + "endcmap\nCMapName currentdict /CMap defineresource pop\nend\nend\n"
        )
        to_unicode = reserve()
        put(to_unicode, stream("", cmap.encode("ascii")))
        x0, y0, x1, y1 = (v * _EM / face.font.units_per_EM for v in face.font.bbox)
        put(num, (f"<< /Type /Font /Subtype /Type3 /Name /{face.postscript_name}"
                  f" /FontBBox [{_num(x0)} {_num(y0)} {_num(x1)} {_num(y1)}]"
                  " /FontMatrix [0.001 0 0 0.001 0 0] /Resources << >>"
                  f" /CharProcs << {charprocs} >>"
                  f" /Encoding << /Type /Encoding /Differences [1 {names}] >>"
                  f" /FirstChar 1 /LastChar {max(n, 1)} /Widths [{widths or '0'}]"
                  f" /ToUnicode {to_unicode} 0 R >>").encode())  # fmt: skip
