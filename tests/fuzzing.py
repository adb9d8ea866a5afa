"""Mutation fuzzing of the file readers: mutators, seed files and the contract every reader keeps.

The contract (issue 8): any input either parses into valid data or raises a
:class:`~robowalk_pin.errors.RobowalkError` whose message names the file and, for the text formats, the
line or column (for XML: the line or the element). Never another exception, never a hang.

Mutations are applied to a valid seed: line-level (delete, duplicate, swap, truncate), token-level
(replace a number or word by an interesting value: NaN, inf, huge, empty, garbage, non-ASCII digits),
byte-level (insert, delete, flip) and, for XML, tree-level (remove, empty, duplicate or rename an
element, replace its text). Each mutation is an ``(kind, position, token)`` triple, so hypothesis can
draw and shrink them and a plain ``random.Random`` can generate them too.
"""

from __future__ import annotations

import contextlib
import copy
import random
import re
import signal
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from pathlib import Path

from robowalk_pin.errors import RobowalkError

#: Values a fuzzer substitutes for a token.
INTERESTING = ("nan", "NaN", "inf", "-inf", "1e999", "-1e308", "1e-320", "0", "-0", "", " ", "abc", "1,5", "1.2.3",
               "0x10", "١٢٣", "\x00", "\ufeff", "true", "-", "e", "9" * 400, "=", "[", "]", "\"", "'", "#", "\t",
               "<", ">", "&amp;", "&bogus;", "endheader", "nRows=3", "version=1", "inDegrees=yes", "time",
               "-1", "1e6", "-1e6", "3.5", "100000000000")

LINE_KINDS = ("delete_line", "duplicate_line", "swap_lines", "truncate", "replace_token", "insert_bytes",
              "delete_bytes", "flip_byte", "insert_line", "blank_line")
XML_KINDS = ("remove_element", "empty_element", "duplicate_element", "rename_element", "set_text",
             "set_attribute")

_TOKEN = re.compile(r"[^\s,;=\[\]\"<>/]+")


def _pick(seq_len: int, position: float) -> int:
    return min(int(position * seq_len), seq_len - 1)


def mutate_text(text: str, kind: str, position: float, token: str) -> str:
    """Apply one line-, token- or byte-level mutation at ``position`` ∈ [0, 1)."""
    if not text:
        return token
    lines = text.split("\n")
    i = _pick(len(lines), position)
    if kind == "delete_line":
        del lines[i]
    elif kind == "duplicate_line":
        lines.insert(i, lines[i])
    elif kind == "swap_lines":
        j = _pick(len(lines), (position * 7.31) % 1.0)
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == "insert_line":
        lines.insert(i, token)
    elif kind == "blank_line":
        lines[i] = ""
    elif kind == "truncate":
        return text[: _pick(len(text), position)]
    elif kind == "replace_token":
        spans = [m.span() for m in _TOKEN.finditer(text)]
        if not spans:
            return text + token
        a, b = spans[_pick(len(spans), position)]
        return text[:a] + token + text[b:]
    elif kind == "insert_bytes":
        k = _pick(len(text), position)
        return text[:k] + token + text[k:]
    elif kind == "delete_bytes":
        k = _pick(len(text), position)
        return text[:k] + text[k + 1 + len(token):]
    elif kind == "flip_byte":
        k = _pick(len(text), position)
        return text[:k] + chr((ord(text[k]) ^ (1 + len(token) % 127)) % 0x110000 or 1) + text[k + 1:]
    else:
        raise ValueError(kind)
    return "\n".join(lines)


def mutate_xml(text: str, kind: str, position: float, token: str) -> str:
    """Apply one tree-level mutation to an XML document (falls back to text mutation if it does not parse)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError:
        return mutate_text(text, "replace_token", position, token)
    elements = list(root.iter())
    parents = {c: p for p in elements for c in p}
    el = elements[_pick(len(elements), position)]
    parent = parents.get(el)
    if kind == "remove_element" and parent is not None:
        parent.remove(el)
    elif kind == "empty_element":
        el.text = None
        for child in list(el):
            el.remove(child)
    elif kind == "duplicate_element" and parent is not None:
        parent.insert(list(parent).index(el), copy.deepcopy(el))
    elif kind == "rename_element":
        el.tag = re.sub(r"[^A-Za-z0-9_]", "", token) or "x"
    elif kind == "set_text":
        el.text = token
    elif kind == "set_attribute":
        el.set("name", token)
    return ET.tostring(root, encoding="unicode")


def mutate(text: str, mutations: Sequence[tuple[str, float, str]], xml: bool = False) -> str:
    """Apply ``mutations`` in turn."""
    for kind, position, token in mutations:
        text = (mutate_xml if kind in XML_KINDS else mutate_text)(text, kind, position, token)
    return text


def random_mutations(rng: random.Random, xml: bool = False, most: int = 4) -> list[tuple[str, float, str]]:
    """Draw 1…``most`` mutations with ``rng`` (the plain random-mutation fuzzer)."""
    kinds = LINE_KINDS + (XML_KINDS * 2 if xml else ())
    out = []
    for _ in range(rng.randint(1, most)):
        token = rng.choice(INTERESTING) if rng.random() < 0.8 else "".join(
            chr(rng.randint(1, 0x2FF)) for _ in range(rng.randint(0, 6)))
        out.append((rng.choice(kinds), rng.random(), token))
    return out


class Hang(Exception):
    """A reader took longer than the per-case limit."""


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise :class:`Hang` if the block runs longer than ``seconds`` (SIGALRM; main thread only)."""
    def _alarm(signum, frame):
        raise Hang(f"reader still running after {seconds} s")

    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def check_reader(reader: Callable[[Path], object], validate: Callable[[object], None], path: Path, text: str,
                 locate: Callable[[RobowalkError], bool], limit_s: float = 20.0) -> str:
    """Write ``text`` to ``path``, read it, and enforce the contract; returns ``"ok"`` or ``"error"``.

    Raises AssertionError (with the input) when the reader raises anything but a RobowalkError, when
    its message does not name the file or fails ``locate``, when the parsed data fail ``validate``, or
    when it hangs.
    """
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        with time_limit(limit_s):
            result = reader(path)
    except RobowalkError as exc:
        message = str(exc)
        assert "\n" not in message.strip() or len(message) < 2000, f"multi-line message: {message!r}"
        assert str(path) in message or path.name in message, f"message does not name the file: {message!r}"
        assert locate(exc), f"message does not locate the fault: {message!r}"
        return "error"
    except Hang as exc:
        raise AssertionError(f"{exc} on input {text[:400]!r}") from None
    except Exception as exc:  # noqa: BLE001 - the contract is about exactly this
        raise AssertionError(f"{type(exc).__name__} escaped: {exc!r} on input {text[:400]!r}") from exc
    validate(result)
    return "ok"
