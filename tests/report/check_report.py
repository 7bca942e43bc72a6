#!/usr/bin/env python3
"""check_report.py — checks of a flexpm report used by test_report.sh.

  check_report.py html REPORT.html [--sections a,b] [--figures x,y] [--text S ...]
      The page parses as HTML (Python's html.parser, every element closed in
      order) and as XML (expat: the page is well-formed polyglot HTML), holds
      the sections and figures named, the texts given, nothing fetched from
      outside (no <script>, <link>, <img>, src=, external url()), and every
      figure is an inline <svg>.  REPORT.md beside it links only figures that
      exist.
  check_report.py png FILE.png
      The PNG decodes and is not blank: at least 2 % of its pixels differ
      from the most common colour, in at least 3 distinct colours.

Exit status 0 when every check passes, 1 with the failures on stderr.
"""
import html.parser
import os
import re
import struct
import sys
import xml.dom.minidom
import zlib

VOID = {"meta", "br", "hr", "img", "input", "link", "area", "base", "col", "embed", "source", "wbr"}


class Tree(html.parser.HTMLParser):
    """Element nesting, ids and counts as an HTML parser sees them."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.errors, self.ids, self.tags = [], [], [], {}

    def handle_starttag(self, tag, attrs):
        self.tags[tag] = self.tags.get(tag, 0) + 1
        for k, v in attrs:
            if k == "id":
                self.ids.append(v)
        if tag not in VOID:
            self.stack.append((tag, self.getpos()))

    def handle_startendtag(self, tag, attrs):
        self.tags[tag] = self.tags.get(tag, 0) + 1
        for k, v in attrs:
            if k == "id":
                self.ids.append(v)

    def handle_endtag(self, tag):
        if not self.stack or self.stack[-1][0] != tag:
            self.errors.append("line %d: </%s> closes %s" % (self.getpos()[0], tag,
                               self.stack[-1] if self.stack else "nothing"))
            return
        self.stack.pop()


def check_html(path, sections, figures, texts):
    fails = []
    text = open(path, encoding="utf-8").read()
    t = Tree()
    t.feed(text)
    t.close()
    fails += t.errors[:5]
    if t.stack:
        fails.append("unclosed elements: %s" % t.stack[:5])
    try:
        xml.dom.minidom.parseString(text.encode("utf-8"))
    except Exception as e:  # expat's message names line and column
        fails.append("not well-formed: %s" % e)
    for bad in ("script", "link", "img", "iframe", "object"):
        if t.tags.get(bad):
            fails.append("<%s> element present" % bad)
    for pat in (r"\bsrc\s*=", r"href\s*=\s*[\"']?(https?:|//)", r"url\(\s*[\"']?(https?:|//)", r"@import"):
        if re.search(pat, text):
            fails.append("external reference matching %s" % pat)
    if len(set(t.ids)) != len(t.ids):
        dup = sorted({i for i in t.ids if t.ids.count(i) > 1})
        fails.append("duplicate ids: %s" % dup[:5])
    for s in sections:
        if s not in t.ids:
            fails.append("section '%s' missing" % s)
    for f in figures:
        if "fig-" + f not in t.ids:
            fails.append("figure '%s' missing" % f)
    if t.tags.get("figure", 0) != t.tags.get("svg", 0):
        fails.append("%d figures but %d inline svg" % (t.tags.get("figure", 0), t.tags.get("svg", 0)))
    for s in texts:
        if s not in text:
            fails.append("text '%s' missing" % s)
    md = os.path.join(os.path.dirname(path), "report.md")
    if os.path.exists(md):
        mtext = open(md, encoding="utf-8").read()
        for link in re.findall(r"\]\((figures/[^)]+)\)", mtext):
            if not os.path.exists(os.path.join(os.path.dirname(path), link)):
                fails.append("report.md links missing %s" % link)
        # Config text is shown verbatim inside fenced code blocks, which
        # Markdown renders as text; outside them nothing may be markup.
        prose = re.sub(r"```text\n.*?\n```", "", mtext, flags=re.S)
        if re.search(r"<script|<b>", prose, re.I):
            fails.append("report.md holds markup outside code blocks")
    return fails


def png_pixels(path):
    """Decode an 8-bit RGB/RGBA PNG (what Chromium writes) to rows of bytes."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                raise ValueError("unsupported PNG type %d/%d" % (depth, ctype))
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride, rows, prev = zlib.decompress(idat), w * bpp, [], bytearray(w * bpp)
    for r in range(h):
        f, line = raw[r * (stride + 1)], bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):  # undo the PNG row filter
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return rows, bpp


def check_png(path):
    rows, bpp = png_pixels(path)
    counts = {}
    for row in rows[::4]:  # every 4th row: enough for the statistics
        for i in range(0, len(row), bpp):
            px = row[i:i + 3]
            counts[px] = counts.get(px, 0) + 1
    total = sum(counts.values())
    common = max(counts.values())
    other = (total - common) / total
    if other < 0.02 or len(counts) < 3:
        return ["%s looks blank: %.2f %% of pixels differ from the background, %d colours"
                % (path, 100 * other, len(counts))]
    print("%s: %.1f %% non-background pixels, %d colours" % (path, 100 * other, len(counts)))
    return []


def main(argv):
    if len(argv) >= 3 and argv[1] == "png":
        fails = check_png(argv[2])
    elif len(argv) >= 3 and argv[1] == "html":
        sections, figures, texts, i = [], [], [], 3
        while i < len(argv):
            if argv[i] == "--sections":
                sections = argv[i + 1].split(",")
            elif argv[i] == "--figures":
                figures = argv[i + 1].split(",")
            elif argv[i] == "--text":
                texts.append(argv[i + 1])
            else:
                print("check_report.py: unknown option %s" % argv[i], file=sys.stderr)
                return 2
            i += 2
        fails = check_html(argv[2], sections, figures, texts)
    else:
        print(__doc__, file=sys.stderr)
        return 2
    for f in fails:
        print("check_report.py: %s: %s" % (argv[2], f), file=sys.stderr)
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
