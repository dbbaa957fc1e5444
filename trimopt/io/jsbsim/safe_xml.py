"""Safe reading of JSBSim XML files: no DTDs, no entities, no external references, size limits.

Files come from anywhere, so they are parsed with :mod:`defusedxml` (entity expansion and
external entities refused) after a size check, and the element count and depth are limited.
Every refusal is one line naming the file.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from xml.etree.ElementTree import Element

from trimopt.errors import ModelFileError

__all__ = ["parse_xml", "probe_file", "recording_reads", "MAX_BYTES", "MAX_ELEMENTS",
           "MAX_DEPTH"]

MAX_BYTES = 8_000_000
MAX_ELEMENTS = 400_000
MAX_DEPTH = 64

_RECORDINGS: list[list] = []  # open recordings of the files read (recording_reads)


def _record(path: Path, data: bytes | None) -> None:
    """Note a file read (``data``) or looked for and absent (``None``) in every recording."""
    if _RECORDINGS:
        entry = (str(path.resolve()), None if data is None else hashlib.sha256(data).hexdigest())
        for rec in _RECORDINGS:
            rec.append(entry)


@contextmanager
def recording_reads() -> Iterator[list]:
    """Record every file :func:`parse_xml` reads and :func:`probe_file` looks for.

    What a cached import is keyed on (:mod:`trimopt.io.jsbsim.model_cache`): a build that
    read these files, with these contents, gives the same model.

    Yields
    ------
    list of (str, str or None)
        ``(resolved path, SHA-256 of the bytes read)``, ``None`` for a file looked for
        and absent; filled as the build reads.
    """
    rec: list = []
    _RECORDINGS.append(rec)
    try:
        yield rec
    finally:
        _RECORDINGS.remove(rec)


def probe_file(path: str | Path) -> bool:
    """Whether ``path`` is a file, recorded (with its content's hash) for the model cache.

    Parameters
    ----------
    path : str or Path
        A file an import may read (an engine file in one of its candidate folders).

    Returns
    -------
    bool
    """
    p = Path(path)
    found = p.is_file()
    if _RECORDINGS:
        try:
            _record(p, p.read_bytes() if found else None)
        except OSError:
            _record(p, None)
    return found


#: JSBSim's own unit conversions (FGXMLElement), to its internal English units
_TO_INTERNAL = {
    "FT": ("FT", 1.0), "IN": ("IN", 1.0), "M": ("FT", 3.2808399), "CM": ("FT", 0.032808399),
    "KM": ("FT", 3280.8399),
    "FT2": ("FT2", 1.0), "M2": ("FT2", 3.2808399 ** 2), "IN2": ("FT2", 1 / 144.0),
    "LBS": ("LBS", 1.0), "KG": ("LBS", 1 / 0.45359237), "SLUG": ("LBS", 14.59390 / 0.45359237),
    "SLUG*FT2": ("SLUG*FT2", 1.0), "KG*M2": ("SLUG*FT2", 1 / 1.35594),
    "RAD": ("RAD", 1.0), "DEG": ("RAD", 3.141592653589793 / 180.0),
}


def parse_xml(path: str | Path) -> Element:
    """Parse ``path`` safely and return its root element.

    Parameters
    ----------
    path : str or Path
        The XML file.

    Returns
    -------
    xml.etree.ElementTree.Element

    Raises
    ------
    ModelFileError
        If the file is missing, too large, not XML, uses a DTD or entities, or has too many
        or too deeply nested elements.
    """
    try:
        import defusedxml
        import defusedxml.ElementTree as DET
    except ImportError:  # pragma: no cover - defusedxml is part of the jsbsim extra
        raise ModelFileError("reading JSBSim files needs defusedxml: "
                             "pip install 'trimopt[jsbsim]'") from None
    p = Path(path)
    if not p.is_file():
        raise ModelFileError(f"{p}: no such file")
    size = p.stat().st_size
    if size > MAX_BYTES:
        raise ModelFileError(f"{p}: {size} bytes is larger than the limit of {MAX_BYTES} "
                             "bytes for a JSBSim file")
    data = p.read_bytes()
    _record(p, data)
    try:
        root = DET.fromstring(data, forbid_dtd=True, forbid_entities=True,
                              forbid_external=True)
    except defusedxml.DefusedXmlException as e:
        raise ModelFileError(f"{p}: refused unsafe XML ({type(e).__name__}: DTDs, entities "
                             "and external references are not allowed)") from None
    except Exception as e:  # noqa: BLE001 - ParseError and friends
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise ModelFileError(f"{p}: not well-formed XML ({msg})") from None
    count = 0
    stack = [(root, 1)]
    while stack:
        el, depth = stack.pop()
        count += 1
        if count > MAX_ELEMENTS:
            raise ModelFileError(f"{p}: more than {MAX_ELEMENTS} elements")
        if depth > MAX_DEPTH:
            raise ModelFileError(f"{p}: elements nested deeper than {MAX_DEPTH}")
        stack.extend((c, depth + 1) for c in el)
    return root


def convert(value: float, unit: str | None, target: str, where: str) -> float:
    """``value`` in ``unit`` converted to JSBSim's internal ``target`` unit."""
    if not unit:
        return value
    u = unit.strip().upper()
    if target == "IN" and u in _TO_INTERNAL and _TO_INTERNAL[u][0] in ("FT", "IN"):
        return value * _TO_INTERNAL[u][1] * (12.0 if _TO_INTERNAL[u][0] == "FT" else 1.0)
    if u not in _TO_INTERNAL or _TO_INTERNAL[u][0] != target:
        raise ModelFileError(f"{where}: unit {unit!r} cannot be converted to {target}")
    return value * _TO_INTERNAL[u][1]


def number(el: Element | None, where: str, target: str | None = None,
           default: float | None = None) -> float:
    """The number in element ``el`` (with its ``unit`` attribute converted to ``target``)."""
    if el is None:
        if default is None:
            raise ModelFileError(f"{where}: missing")
        return default
    try:
        v = float((el.text or "").strip())
    except ValueError:
        raise ModelFileError(f"{where}: {el.text!r} is not a number") from None
    return convert(v, el.get("unit"), target, where) if target else v


def triplet(el: Element, where: str, target: str, names=("x", "y", "z")) -> tuple:
    """An (x, y, z) or (roll, pitch, yaw) triplet in ``target`` units (missing ones 0)."""
    unit = el.get("unit")
    out = []
    for n in names:
        c = el.find(n)
        v = number(c, f"{where}/{n}", default=0.0) if c is not None else 0.0
        out.append(convert(v, unit, target, where))
    return tuple(out)
