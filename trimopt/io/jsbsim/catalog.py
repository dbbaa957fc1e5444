"""Finding JSBSim aircraft: the installed ``jsbsim`` package's aircraft folder, or a path."""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import TYPE_CHECKING

from trimopt.errors import ModelFileError

if TYPE_CHECKING:
    from trimopt.model import Model

__all__ = ["jsbsim_aircraft_dir", "jsbsim_aircraft_names", "jsbsim_aircraft_path",
           "load_jsbsim", "survey_jsbsim", "PREFIX"]

PREFIX = "jsbsim:"
_CACHE: dict = {}


def jsbsim_aircraft_dir() -> Path:
    """The ``aircraft`` folder of the installed ``jsbsim`` package.

    Returns
    -------
    Path

    Raises
    ------
    ModelFileError
        If the ``jsbsim`` package is not installed.
    """
    import importlib.util

    # the package folder without importing the package (its C++ extension takes longer to
    # load than a warm import of an aircraft); jsbsim.get_default_root_dir() is that folder
    spec = importlib.util.find_spec("jsbsim")
    if spec is None:
        raise ModelFileError("jsbsim: models need the jsbsim package: "
                             "pip install 'trimopt[jsbsim]'")
    for folder in spec.submodule_search_locations or ():
        if (Path(folder) / "aircraft").is_dir():
            return Path(folder) / "aircraft"
    import jsbsim

    return Path(jsbsim.get_default_root_dir()) / "aircraft"


def jsbsim_aircraft_names() -> list[str]:
    """Names of the package's aircraft (folders holding ``<name>/<name>.xml``).

    Returns
    -------
    list of str
    """
    root = jsbsim_aircraft_dir()
    return sorted(d.name for d in root.iterdir() if (d / f"{d.name}.xml").is_file())


def jsbsim_aircraft_path(name_or_path: str | Path) -> Path:
    """The aircraft file of ``jsbsim:<name>``, ``<name>`` or a path to an XML file.

    Parameters
    ----------
    name_or_path : str or Path
        ``jsbsim:c172x``, ``c172x`` or ``path/to/aircraft.xml``.

    Returns
    -------
    Path

    Raises
    ------
    ModelFileError
        If there is no such aircraft (the message lists the package's).
    """
    s = str(name_or_path)
    if s.startswith(PREFIX):
        s = s[len(PREFIX):]
    p = Path(s)
    if p.suffix.lower() == ".xml":
        if not p.is_file():
            raise ModelFileError(f"{p}: no such JSBSim aircraft file")
        return p
    f = jsbsim_aircraft_dir() / s / f"{s}.xml"
    if not f.is_file():
        names = jsbsim_aircraft_names()
        raise ModelFileError(f"jsbsim:{s}: no such aircraft in the jsbsim package; it has "
                             + ", ".join(names))
    return f


def load_jsbsim(name_or_path: str | Path, **options: object) -> "Model":
    """Build the longitudinal or 6-DOF Model of a JSBSim aircraft (cached by the content of
    every file read and the options, in the process and on disk:
    :mod:`trimopt.io.jsbsim.model_cache`).

    Parameters
    ----------
    name_or_path : str or Path
        ``jsbsim:c172x``, ``c172x`` or a path to an aircraft XML file.
    **options
        ``bind`` (property -> constant), ``gear``, ``flap_full_deg``, ``aircraft_class``
        (see :func:`trimopt.io.jsbsim.builder.jsbsim_model`); ``propulsion`` may only be
        ``None`` or ``"thrust"``; ``dynamics`` ``"longitudinal"`` (default) or
        ``"six_dof"`` (:func:`trimopt.io.jsbsim.six_dof.jsbsim_six_dof_model`).

    Returns
    -------
    Model

    Raises
    ------
    ModelFileError
        If the file does not import: an aircraft imports only when all six axes (and
        the rest of the file) translate, whichever model is asked for.
    """
    prop = options.pop("propulsion", None)
    if prop not in (None, "thrust"):
        raise ModelFileError(f"{name_or_path}: propulsion {prop!r}: JSBSim models take the "
                             "total thrust as the input (propulsion = 'thrust')")
    dynamics = options.pop("dynamics", None) or "longitudinal"
    if dynamics not in ("longitudinal", "six_dof"):
        raise ModelFileError(f"dynamics {dynamics!r} is not allowed; choose one of "
                             "longitudinal, six_dof")
    path = jsbsim_aircraft_path(name_or_path)
    s = str(name_or_path)
    name = s if s.startswith(PREFIX) else f"{PREFIX}{path.stem}"
    try:
        content = path.read_bytes()
    except OSError as exc:
        raise ModelFileError(f"{path}: cannot read the aircraft file ({exc})") from None
    return _cached_model(path, content, name, dynamics, options)


def _cached_model(path: Path, content: bytes, name: str, dynamics: str,
                  options: dict) -> "Model":
    """The Model of one import: from this process, from the disk cache or built.

    Keyed by the content of every file the import reads
    (:mod:`trimopt.io.jsbsim.model_cache`); a build that succeeds is cached for both
    dynamics, since the longitudinal import builds the 6-DOF model too.
    """
    import trimopt.io.jsbsim.model_cache as model_cache

    def key(dyn):
        return model_cache.model_key(path, content, name, dyn, options)

    k = key(dynamics)
    hit = _CACHE.get(k)
    if hit is not None and model_cache.files_unchanged(hit[1]):
        return hit[0]
    entry = model_cache.load_entry(k)
    if entry is not None:
        _CACHE[k] = entry
        return entry[0]
    from trimopt.io.jsbsim.builder import jsbsim_model
    from trimopt.io.jsbsim.safe_xml import recording_reads
    from trimopt.io.jsbsim.six_dof import jsbsim_six_dof_model

    # an aircraft imports only when all six axes translate: the 6-DOF model is built (and
    # kept) for a longitudinal import too, so a lateral function the importer cannot read
    # refuses the file whichever model is asked for
    six = None
    if dynamics == "longitudinal":
        k6 = key("six_dof")
        six = _CACHE.get(k6)
        if six is None or not model_cache.files_unchanged(six[1]):
            six = model_cache.load_entry(k6)
    with recording_reads() as files:
        built = {}
        if dynamics == "longitudinal":
            built["longitudinal"] = jsbsim_model(path, name=name, **options)
        if six is None:
            built["six_dof"] = jsbsim_six_dof_model(path, name=name, **options)
    files = list(dict.fromkeys(files + (list(six[1]) if six is not None else [])))
    main = (str(path.resolve()), hashlib.sha256(content).hexdigest())
    for dyn, model in built.items():
        _CACHE[key(dyn)] = (model, files)
        if main in files:  # the file built is the one keyed (not edited meanwhile)
            model_cache.store_entry(key(dyn), model, files)
    return built[dynamics]


def survey_jsbsim(names: list[str] | None = None) -> list[tuple[str, bool, str]]:
    """Which of the package's aircraft import.

    Parameters
    ----------
    names : list of str, optional
        Aircraft to try (default all of :func:`jsbsim_aircraft_names`).

    Returns
    -------
    list of (str, bool, str)
        ``(name, imports, note)``: the class and engine count, or the first unsupported
        feature (one line) when it does not import.
    """
    out = []
    for n in names or jsbsim_aircraft_names():
        try:
            m = load_jsbsim(n)
            out.append((n, True, f"Class {m.options['aircraft_class']}, "
                              f"{int(m.constants['n_engines'])} engine(s)"))
        except ModelFileError as e:
            out.append((n, False, str(e).splitlines()[0]))
    return out
