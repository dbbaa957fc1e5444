"""``trimopt models``: list the embedded model files; ``--jsbsim`` lists the aircraft of the
installed ``jsbsim`` package and whether each imports (or its first unsupported feature)."""

from __future__ import annotations

from trimopt.io.catalog import list_models

__all__ = ["register", "run"]


def register(sub: object) -> None:
    """Add the ``models`` sub-command to an argparse sub-parsers object.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The sub-parsers.
    """
    p = sub.add_parser("models", help="list the embedded models (--jsbsim: JSBSim aircraft)")
    p.add_argument("--jsbsim", action="store_true",
                   help="list the jsbsim package's aircraft and whether each imports")
    p.set_defaults(func=run)


def run(args: object) -> int:
    """List the embedded models, or with ``--jsbsim`` the JSBSim aircraft.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options.

    Returns
    -------
    int
        Exit status 0.
    """
    if getattr(args, "jsbsim", False):
        from trimopt.io.jsbsim import jsbsim_aircraft_dir, survey_jsbsim

        root = str(jsbsim_aircraft_dir()) + "/"
        rows = survey_jsbsim()
        width = max(len(r[0]) for r in rows)
        for name, ok, note in rows:
            state = "imports " if ok else "refused "
            print(f"jsbsim:{name:<{width}}  {state} {note.replace(root, '')}")
        return 0
    rows = list_models()
    width = max(len(r[0]) for r in rows)
    for name, kind, desc in rows:
        print(f"{name:<{width}}  {kind:<22}  {desc}")
    return 0
