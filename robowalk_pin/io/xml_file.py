"""XML model files parsed with the source line of every element, so errors can name the line.

``xml.etree`` drops line numbers, so :func:`parse_xml` drives expat itself and feeds an
``ElementTree.TreeBuilder`` (the same elements :func:`xml.etree.ElementTree.fromstring` gives),
recording the line where each element starts. Malformed input — bad syntax, an unknown encoding,
undefined entities — becomes a :class:`~robowalk_pin.errors.ModelFileError` with the line and column.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

from ..errors import ModelFileError
from .bounded import MODEL_LIMIT_BYTES, read_bounded

__all__ = [
    "XmlDocument", "parse_xml", "read_xml",
]

_NAME_IN = re.compile(r"name=[\"']([^\"']+)[\"']|'([^']+)'")


class XmlDocument:
    """A parsed XML file: its root element and the 1-based line where each element starts.

    Args:
        root: the root element.
        lines: ``id(element)`` → line (the document keeps the elements alive, so ids are stable).
        path: the file, for messages.
    """

    def __init__(self, root: ET.Element, lines: dict[int, int], path: str):
        self.root = root
        self.path = path
        self._lines = lines
        self._by_name: dict[str, list[ET.Element]] = {}
        for el in root.iter():
            name = el.get("name")
            if name:
                self._by_name.setdefault(name, []).append(el)

    def line(self, element: ET.Element | None) -> int | None:
        """Line where ``element`` starts (None for an element of another document or None)."""
        return None if element is None else self._lines.get(id(element))

    def line_of(self, name: str, tag: str | None = None) -> int | None:
        """Line of the first element with attribute ``name`` (and ``tag``, if given), else None."""
        for el in self._by_name.get(name, ()):
            if tag is None or el.tag == tag:
                return self.line(el)
        return None

    def locate(self, text: str) -> int | None:
        """Line of the first element named in ``text`` (``name="x"`` or ``'x'``), else None."""
        for match in _NAME_IN.finditer(text):
            line = self.line_of(match.group(1) or match.group(2))
            if line is not None:
                return line
        return None

    def fail(self, element: str | None, message: str, el: ET.Element | None = None) -> ModelFileError:
        """A :class:`ModelFileError` for ``element``, with the line of ``el`` or of the element it names."""
        line = self.line(el)
        if line is None and element:
            line = self.locate(element)
        return ModelFileError(self.path, element, message, line=line)


def parse_xml(data: bytes | str, where: str) -> XmlDocument:
    """Parse XML ``data`` (bytes honour the encoding declaration) with element lines.

    Raises:
        ModelFileError: malformed XML, with ``line`` and ``column`` (1-based).
    """
    builder = ET.TreeBuilder()
    lines: dict[int, int] = {}
    parser = expat.ParserCreate()
    parser.buffer_text = True

    def start(tag, attrs):
        lines[id(builder.start(tag, attrs))] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(data, True)
        root = builder.close()
    except expat.ExpatError as exc:
        reason = expat.errors.messages.get(exc.code, str(exc).split(":")[0])
        raise ModelFileError(where, None, f"malformed XML: {reason}", line=exc.lineno,
                             column=exc.offset + 1) from None
    except (LookupError, ValueError, UnicodeError, AssertionError) as exc:  # unknown/invalid encoding
        raise ModelFileError(where, None, f"malformed XML: {exc}", line=parser.CurrentLineNumber or 1) from None
    return XmlDocument(root, lines, where)


def read_xml(path: str | Path, what: str) -> XmlDocument:
    """Read and parse the XML file ``path`` (``what`` names it in the messages, e.g. "OpenSim model").

    Raises:
        ModelFileError: the file cannot be read, or is malformed (with line and column).
    """
    where = str(path)
    try:
        data = read_bounded(path, MODEL_LIMIT_BYTES, what, lambda msg: ModelFileError(where, None, msg))
    except OSError as exc:
        raise ModelFileError(where, None, f"cannot read the {what}: {exc.strerror or exc}") from None
    return parse_xml(data, where)
