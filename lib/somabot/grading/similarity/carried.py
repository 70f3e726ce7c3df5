"""Code carried into an answer as text: the signals, and the text itself to compare.

The sandbox gives an answer only what its question allows, so a student who wants
graphlib or networkx anyway has to bring the code in as *data*: the source of the
masked module pasted into a string and ``exec``'d, a base64 zip of a package loaded with
``zipimport``. A similarity tool that tokenises code sees such a string as one token, so
this module looks inside: it reports the signals (a call to ``exec``/``eval``/
``compile``, a module that decodes or imports text, a long string literal, a base64
blob) and returns the text the string holds -- Python source in a literal, the files of
a base64 zip -- so that it can be compared with the known sources like any answer.

A signal is a reason for the instructor to read the cell, never a grade: a student may
have good reasons to write ``re.compile`` (not a signal: only the bare builtins count)
or to paste a long text.
"""

from __future__ import annotations

import ast
import base64
import binascii
import bz2
import io
import lzma
import re
import zipfile
import zlib
from dataclasses import dataclass, field

#: Builtins that turn text into running code.
RUNS_TEXT = frozenset({"exec", "eval", "compile"})
#: Modules that decode, unpack or import text (their use in a unit's answer is rare).
TEXT_MODULES = frozenset({"base64", "binascii", "codecs", "zlib", "gzip", "bz2", "lzma",
                          "zipfile", "zipimport", "marshal", "pickle", "importlib", "runpy"})
#: A string literal shorter than this is never looked into.
MIN_LITERAL = 200
#: A string literal at least this long is a signal whatever it holds.
LONG_LITERAL = 2000
#: At most this many characters of text found inside literals are kept for comparing.
MAX_TEXT = 2_000_000
#: At most this many files of a zip are read.
MAX_MEMBERS = 200
#: A string of plain text at least this long is an answer's value (a plan, a program),
#: compared as text.
MIN_WORDS = 24

_BASE64 = re.compile(r"[A-Za-z0-9+/\-_=\s]+")


@dataclass(frozen=True)
class Signal:
    """One reason to read a cell: where (1-based line of the cell) and what."""

    line: int
    what: str

    def __str__(self) -> str:
        return f"line {self.line}: {self.what}"


@dataclass
class Carried:
    """What :func:`examine` found in one cell."""

    signals: list[Signal] = field(default_factory=list)
    #: (label, text): code found inside the cell's strings, to be compared as code
    texts: list[tuple[str, str]] = field(default_factory=list)
    #: characters of such text left out past :data:`MAX_TEXT`
    left_out: int = 0
    #: the cell with each long string literal replaced by a short placeholder, its lines
    #: kept: what is compared of the cell itself (a tokeniser makes one token of a
    #: string, but one per escape sequence in it)
    shown: str = ""
    #: (line, text) of the cell's strings of plain text: a value answer's content, which
    #: a code tokeniser reduces to one token
    words: list[tuple[int, str]] = field(default_factory=list)

    def add_text(self, label: str, text: str) -> None:
        room = MAX_TEXT - sum(len(t) for _, t in self.texts)
        if len(text) > room:
            self.left_out += len(text) - max(room, 0)
            text = text[:max(room, 0)]
        if text:
            self.texts.append((label, text))


def parse(source: str) -> ast.Module | None:
    """The cell's syntax tree; IPython's ``%magic`` and ``!shell`` lines blanked first.
    None when it is not Python."""
    for text in (source, _without_magics(source)):
        try:
            return ast.parse(text)
        except (SyntaxError, ValueError, RecursionError, MemoryError):
            continue
    return None


def _without_magics(source: str) -> str:
    return "\n".join("" if line.lstrip().startswith(("%", "!")) else line
                     for line in source.split("\n"))


def examine(source: str) -> Carried:
    """The signals of code carried in as text in one cell, and that text."""
    found = Carried(shown=source)
    tree = parse(source)
    if tree is None:
        _examine_text(source, found)
        return found
    inner = {id(v) for n in ast.walk(tree) if isinstance(n, ast.JoinedStr) for v in n.values}
    spans = []
    for node in ast.walk(tree):
        line = getattr(node, "lineno", 1)
        if isinstance(node, ast.Call):
            name = _called(node.func)
            if name in RUNS_TEXT:
                found.signals.append(Signal(line, f"calls {name}(), which runs text as code"))
            elif name == "__import__" or name == "import_module":
                for arg in node.args[:1]:
                    if isinstance(arg, ast.Constant) and _root(arg.value) in TEXT_MODULES:
                        found.signals.append(Signal(line, f"imports {arg.value} by name"))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""])
            for name in names:
                if _root(name) in TEXT_MODULES:
                    found.signals.append(Signal(line, f"imports {name}, which decodes or "
                                                      "loads text"))
        elif isinstance(node, ast.Attribute) and node.attr == "ModuleType":
            found.signals.append(Signal(line, "makes a module object (types.ModuleType)"))
        elif isinstance(node, ast.Constant) and isinstance(node.value, (str, bytes)):
            if node.value in RUNS_TEXT or node.value in TEXT_MODULES:
                found.signals.append(Signal(line, f"names {node.value!r} in a string"))
            kind = _literal(node.value, line, len(source), found)
            if id(node) in inner:
                continue
            if len(node.value) >= MIN_LITERAL:
                spans.append(node)
            if kind is None and isinstance(node.value, str) and len(node.value) >= MIN_WORDS:
                found.words.append((line, node.value))
    found.shown = _collapse(source, spans)
    found.signals.sort(key=lambda s: s.line)
    return found


def _collapse(source: str, literals: list[ast.Constant]) -> str:
    """``source`` with each of these literals replaced by ``"<string of N characters>"``
    followed by as many line breaks as the literal spanned."""
    lines = source.split("\n")
    done = None
    for node in sorted(literals, key=lambda n: (n.lineno, n.col_offset), reverse=True):
        end = (node.end_lineno, node.end_col_offset)
        if done is not None and end > done:
            continue  # overlaps one replaced already
        a, b = node.lineno - 1, node.end_lineno - 1
        head = lines[a].encode("utf-8")[:node.col_offset].decode("utf-8", "replace")
        tail = lines[b].encode("utf-8")[node.end_col_offset:].decode("utf-8", "replace")
        kind = "bytes" if isinstance(node.value, bytes) else "string"
        lines[a:b + 1] = [f'{head}"<{kind} of {len(node.value):,} characters>"'] + [""] * (b - a)
        lines[b] += tail
        done = (node.lineno, node.col_offset)
    return "\n".join(lines)


def _called(func: ast.expr) -> str | None:
    if isinstance(func, ast.Name):
        return func.id
    if isinstance(func, ast.Attribute):
        if isinstance(func.value, ast.Name) and func.value.id in ("builtins", "__builtins__"):
            return func.attr
        if func.attr == "import_module":
            return "import_module"
    return None


def _root(name: object) -> str:
    return name.split(".")[0] if isinstance(name, str) else ""


def _literal(value: str | bytes, line: int, cell_size: int, found: Carried) -> str | None:
    """Look into a long literal; what it is ("bytes", "base64", "code") or None."""
    if len(value) < MIN_LITERAL:
        return None
    size = f"a string literal of {len(value):,} characters"
    if isinstance(value, bytes):
        kind = _unpack(value, f"the bytes at line {line}", found)
        found.signals.append(Signal(line, f"{size} of bytes ({kind})"))
        return "bytes"
    raw = _base64(value)
    if raw is not None:
        kind = _unpack(raw, f"the base64 text at line {line}", found)
        found.signals.append(Signal(line, f"{size} is base64 of {kind}"))
        return "base64"
    if _is_code(value):
        found.add_text(f"Python source in the string literal at line {line}", value)
        found.signals.append(Signal(line, f"{size} holds Python source"))
        return "code"
    if len(value) >= LONG_LITERAL:
        share = len(value) / max(cell_size, 1)
        found.signals.append(Signal(line, f"{size} ({share:.0%} of the cell)"))
    return None


def _is_code(text: str) -> bool:
    """Python with at least one definition, import or loop: not a plan or a program of
    the robot language, which can parse as bare names."""
    tree = parse(text)
    return tree is not None and any(
        isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Import,
                       ast.ImportFrom, ast.For, ast.While, ast.With)) for n in ast.walk(tree))


def _base64(text: str) -> bytes | None:
    if not _BASE64.fullmatch(text) or any(" " in line.strip() for line in text.split("\n")):
        return None  # prose has spaces between its words; a blob only between its lines
    compact = "".join(text.split())
    if len(compact) < MIN_LITERAL or compact.isalpha() or compact.isdigit():
        return None
    padded = compact + "=" * (-len(compact) % 4)
    try:
        return base64.b64decode(padded, validate=True)
    except (binascii.Error, ValueError):
        pass
    try:
        return base64.urlsafe_b64decode(padded)
    except (binascii.Error, ValueError):
        return None


def _unpack(data: bytes, where: str, found: Carried) -> str:
    """What ``data`` is, in words; the Python files or text in it kept for comparing."""
    if data[:4] == b"PK\x03\x04":
        return _zip(data, where, found)
    for magic, name, decompress in ((b"\x1f\x8b", "gzip", _gunzip), (b"BZh", "bz2", _bunzip),
                                    (b"\xfd7zXZ", "xz", _unxz), (b"\x78", "zlib", _inflate)):
        if data.startswith(magic):
            inner = decompress(data)
            if inner is not None:
                return f"{name}-compressed " + _unpack(inner, where, found)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return f"{len(data):,} bytes of binary data"
    if _is_code(text):
        found.add_text(f"Python source decoded from {where}", text)
        return f"Python source ({len(text):,} characters)"
    return f"text ({len(text):,} characters)"


def _zip(data: bytes, where: str, found: Carried) -> str:
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as z:
            infos = z.infolist()
            names = [i for i in infos if i.filename.endswith(".py")][:MAX_MEMBERS]
            for info in names:
                room = MAX_TEXT - sum(len(t) for _, t in found.texts)
                if info.file_size > room:
                    found.left_out += info.file_size
                    continue
                with z.open(info) as f:
                    text = f.read(room + 1).decode("utf-8", errors="replace")
                found.add_text(f"{info.filename} in the zip of {where}", text)
    except (zipfile.BadZipFile, OSError, EOFError, RuntimeError, NotImplementedError,
            ValueError, zlib.error, lzma.LZMAError):
        return f"a zip archive that cannot be read ({len(data):,} bytes)"
    return f"a zip archive of {len(infos)} files, {len(names)} of them Python"


def _bounded(decompressor, data: bytes) -> bytes | None:
    try:
        out = decompressor.decompress(data, MAX_TEXT + 1)
    except (OSError, EOFError, ValueError, zlib.error, lzma.LZMAError):
        return None
    return out[:MAX_TEXT]


def _gunzip(data: bytes) -> bytes | None:
    return _bounded(zlib.decompressobj(31), data)


def _inflate(data: bytes) -> bytes | None:
    return _bounded(zlib.decompressobj(), data)


def _bunzip(data: bytes) -> bytes | None:
    return _bounded(bz2.BZ2Decompressor(), data)


def _unxz(data: bytes) -> bytes | None:
    return _bounded(lzma.LZMADecompressor(), data)


_TEXT_PATTERNS = [
    (re.compile(r"(?<![\w.])(exec|eval|compile)\s*\("), "calls {0}(), which runs text as code"),
    (re.compile(r"^\s*(?:import|from)\s+(" + "|".join(sorted(TEXT_MODULES)) + r")\b", re.M),
     "imports {0}, which decodes or loads text"),
    (re.compile(f"[A-Za-z0-9+/]{{{MIN_LITERAL},}}"), "a run of {1:,} base64 characters"),
]


def _examine_text(source: str, found: Carried) -> None:
    """Signals in a cell that is not Python (a syntax error): by pattern only."""
    for pattern, what in _TEXT_PATTERNS:
        for m in pattern.finditer(source):
            line = source.count("\n", 0, m.start()) + 1
            first = m.group(1) if m.groups() else ""
            found.signals.append(Signal(line, what.format(first, len(m.group(0)))))
