"""Every public function and method has a numpydoc docstring and type hints.

Modelled on python-control's ``control/tests/docstrings_test.py``: walk every module of
the package, take what it exports in ``__all__``, and check that

- functions and public methods have a docstring with a ``Parameters`` section naming
  every parameter (when there are any) and a ``Returns`` (or ``Yields``) section unless
  they are annotated ``-> None``;
- every parameter and the return value carry a type hint;
- classes have a docstring.

The parser is numpydoc's section syntax (a title line underlined with dashes); a
parameter counts as documented when a line of its section starts with its name (several
names may share one line, ``x, u, p : ndarray``).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import pytest

import trimopt

SECTION = re.compile(r"^\s*(Parameters|Returns|Yields|Raises|Attributes|Notes|Examples|"
                     r"See Also|References|Other Parameters|Warnings)\s*\n\s*-{3,}\s*$",
                     re.M)


def _modules():
    for info in pkgutil.walk_packages(trimopt.__path__, "trimopt."):
        if info.name.startswith(("trimopt.models", "trimopt.problems")):
            continue
        yield importlib.import_module(info.name)


def _sections(doc: str) -> dict[str, str]:
    out, marks = {}, list(SECTION.finditer(doc))
    for i, m in enumerate(marks):
        end = marks[i + 1].start() if i + 1 < len(marks) else len(doc)
        out[m.group(1)] = doc[m.end():end]
    return out


def _documented(section: str) -> set[str]:
    names = set()
    for line in section.splitlines():
        if line.strip() and not line.startswith(" " * 8) and ":" in line or (
                line.strip() and not line.startswith(" " * 8) and re.match(r"^\s*\*{0,2}\w", line)):
            head = line.split(":")[0]
            for n in head.split(","):
                names.add(n.strip().lstrip("*"))
    return names


def _problems(name: str, fn) -> list[str]:
    doc = inspect.getdoc(fn) or ""
    if not doc:
        return [f"{name}: no docstring"]
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return []
    params = [p for p in sig.parameters.values() if p.name not in ("self", "cls")]
    secs = _sections(doc)
    errs = []
    if params:
        if "Parameters" not in secs and "Other Parameters" not in secs:
            errs.append(f"{name}: no Parameters section")
        else:
            have = _documented(secs.get("Parameters", "") + "\n" + secs.get("Other Parameters", ""))
            missing = [p.name for p in params if p.name not in have]
            if missing:
                errs.append(f"{name}: parameters not documented: {missing}")
    returns_none = sig.return_annotation in (None, "None")
    if not returns_none and "Returns" not in secs and "Yields" not in secs:
        errs.append(f"{name}: no Returns section")
    unhinted = [p.name for p in params if p.annotation is inspect.Parameter.empty]
    if unhinted:
        errs.append(f"{name}: parameters without type hints: {unhinted}")
    if sig.return_annotation is inspect.Signature.empty:
        errs.append(f"{name}: no return type hint")
    return errs


def _public_callables():
    seen = set()
    for mod in _modules():
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr, None)
            if obj is None or id(obj) in seen:
                continue
            if getattr(obj, "__module__", mod.__name__) != mod.__name__:
                continue  # re-exported: checked where it is defined
            seen.add(id(obj))
            qual = f"{mod.__name__}.{attr}"
            if inspect.isclass(obj):
                yield qual, obj, "class"
                for mname, meth in vars(obj).items():
                    if mname.startswith("_") or isinstance(meth, property):
                        continue
                    if isinstance(meth, (staticmethod, classmethod)):
                        meth = meth.__func__
                    if inspect.isfunction(meth):
                        yield f"{qual}.{mname}", meth, "function"
            elif inspect.isfunction(obj):
                yield qual, obj, "function"


def test_every_module_has_a_docstring_and_all():
    bad = [m.__name__ for m in _modules()
           if not (m.__doc__ or "").strip() or not hasattr(m, "__all__")]
    assert not bad, f"modules without a docstring or __all__: {bad}"


def test_public_functions_have_numpydoc_and_type_hints():
    errs = []
    for qual, obj, kind in _public_callables():
        if kind == "class":
            if not (obj.__doc__ or "").strip():
                errs.append(f"{qual}: class without docstring")
        else:
            errs.extend(_problems(qual, obj))
    assert not errs, f"{len(errs)} docstring problems:\n" + "\n".join(errs)


@pytest.mark.parametrize("text, names", [
    ("x : float\n    What.\ny, z : int\n    Both.\n", {"x", "y", "z"}),
    ("**kwargs\n    Passed on.\n", {"kwargs"}),
])
def test_the_section_parser_reads_numpydoc(text, names):
    assert names <= _documented(text)
