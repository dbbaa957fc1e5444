"""Mutation score of the core numerical modules (``make mutants``; not part of ``make test``).

Runs cosmic-ray module by module over a *stable copy* of the code (``git archive`` of one
commit into a work directory, so edits in the worktree during a long run change nothing),
with the fast tests listed for each module in ``tests/mutation/modules.toml`` and a
per-mutant timeout of a few times the unmutated test time.

A mutant is *killed* when the tests fail or time out, *survives* when they pass. Mutants
are drawn at random (``--sample`` per module, ``--seed``) from all the sites of the
operators in ``modules.toml``; the score is killed / (killed + survived) over the drawn
mutants, with its 95 % Wilson interval, written to ``<workdir>/<module>.json`` together
with the diff of every survivor, and one table for ``docs/testing.md``.

Usage::

    python tests/mutation/mutants.py [--modules physics,steady] [--sample 40] [--seed 1]
                                     [--workdir build/mutants] [--commit HEAD]
                                     [--max-seconds 240] [--avoid build/mutants-seed1]
    python tests/mutation/mutants.py --recheck --modules physics --commit HEAD

A session already in ``workdir`` continues where it stopped; ``--max-seconds`` stops a
session between two mutants (run it again to continue), so a long run goes in short
chunks. ``--avoid DIR`` leaves out of the draw every mutant drawn by the sessions in
``DIR`` (the same file, operator, source line and column), so a second sample with
another seed adds new mutants instead of repeating old ones. ``--recheck`` runs the
survivors of finished sessions again on another commit (after tests were written to kill
them).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SPEC = Path(__file__).with_name("modules.toml")
CR = str(Path(sys.executable).with_name("cosmic-ray"))


def stable_copy(commit: str, workdir: Path) -> Path:
    """Extract ``commit`` of the repository into ``workdir/src`` (once per commit).

    Parameters
    ----------
    commit : str
        A commit of the repository (``HEAD`` is resolved first).
    workdir : Path
        Work directory of the run.

    Returns
    -------
    Path
        The source copy, with ``trimopt.models``/``trimopt.problems`` linked as the
        package maps them.
    """
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", commit], check=True,
                         capture_output=True, text=True).stdout.strip()
    src = workdir / f"src-{sha[:10]}"
    if not (src / "trimopt").is_dir():
        tmp = workdir / f"tmp-{sha[:10]}"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", sha], check=True,
                                 capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(tmp)], input=archive, check=True)
        for pkg in ("models", "problems"):  # pyproject's package-dir mapping
            (tmp / "trimopt" / pkg).symlink_to(Path("..") / pkg)
        tmp.rename(src)
    return src


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Return the 95 % Wilson score interval of a proportion.

    Parameters
    ----------
    k : int
        Successes.
    n : int
        Trials.
    z : float
        Normal quantile.

    Returns
    -------
    tuple of float
        Lower and upper bound (0, 1 when ``n == 0``).
    """
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def _site_key(path: str, operator: str, line: str, col: int) -> tuple:
    return (str(path), operator, line.strip(), col)


def drawn_sites(workdirs: list[Path], name: str) -> set:
    """Return the sites of the mutants drawn by earlier sessions of one module.

    Parameters
    ----------
    workdirs : list of Path
        Work directories of earlier runs (a missing ``<name>.sqlite`` is skipped).
    name : str
        Module key in ``modules.toml``.

    Returns
    -------
    set
        ``(file, operator, source line, column)`` of every mutant the sessions ran; the
        source line is read from the mutant's diff, so it matches across commits as long
        as the line is unchanged.
    """
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import WorkerOutcome

    keys = set()
    for wd in workdirs:
        session = Path(wd) / f"{name}.sqlite"
        if not session.exists():
            continue
        with use_db(str(session), WorkDB.Mode.open) as db:
            for item, res in db.completed_work_items:
                if res.worker_outcome == WorkerOutcome.SKIPPED or not res.diff:
                    continue
                old = [ln[1:] for ln in res.diff.splitlines()
                       if ln.startswith("-") and not ln.startswith("---")]
                if old:
                    m = item.mutations[0]
                    keys.add(_site_key(m.module_path, m.operator_name, old[0],
                                       m.start_pos[1]))
    return keys


def _env(src: Path, workdir: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(src)
    env["TRIMOPT_NO_COMPILE"] = "1"  # a C build per mutant would dominate the run
    env["TRIMOPT_CACHE_DIR"] = str(workdir / "cache")
    return env


def run_module(name: str, mod: dict, operators: list[str], src: Path, workdir: Path,
               sample: int, seed: int, max_seconds: float = 0.0,
               avoid: list[Path] | None = None) -> dict:
    """Initialise (once), sample and execute one module's cosmic-ray session.

    Parameters
    ----------
    name : str
        Module key in ``modules.toml``.
    mod : dict
        Its ``files`` and ``tests``.
    operators : list of str
        Operators to keep.
    src : Path
        The stable source copy.
    workdir : Path
        Work directory (sessions, configs, results).
    sample : int
        Mutants drawn at random (0: all).
    seed : int
        Seed of the draw.
    max_seconds : float
        Stop starting mutants after this long (0: run every drawn mutant); a later
        call continues with the mutants still pending.
    avoid : list of Path, optional
        Work directories of earlier runs whose drawn mutants are left out of the draw.

    Returns
    -------
    dict
        Counts, score, interval, mutants still pending and the survivors' diffs.
    """
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

    env = _env(src, workdir)
    tests = " ".join(mod["tests"])
    cmd = f"{sys.executable} -m pytest -x -q -p no:cacheprovider {tests}"
    session = workdir / f"{name}.sqlite"
    cfg = workdir / f"{name}.toml"
    if not session.exists():
        t0 = time.perf_counter()
        base = subprocess.run(cmd, shell=True, cwd=src, env=env, capture_output=True,
                              text=True)
        base_s = time.perf_counter() - t0
        if base.returncode != 0:
            raise SystemExit(f"{name}: the unmutated tests fail:\n{base.stdout[-2000:]}")
        timeout = max(60.0, 4 * base_s)
        cfg.write_text(
            "[cosmic-ray]\n"
            f"module-path = {json.dumps(mod['files'])}\n"
            f"timeout = {timeout:.0f}\n"
            "excluded-modules = []\n"
            f"test-command = {json.dumps(cmd)}\n"
            "[cosmic-ray.distributor]\nname = \"local\"\n")
        subprocess.run([CR, "init", str(cfg),
                        str(session)], cwd=src, env=env, check=True)
        keep = set(operators)
        with use_db(str(session), WorkDB.Mode.open) as db:
            items = list(db.pending_work_items)
            wanted = [it.job_id for it in items
                      if all(m.operator_name in keep for m in it.mutations)]
            old = drawn_sites(avoid or [], name)
            lines: dict = {}

            def key(it):
                m = it.mutations[0]
                if m.module_path not in lines:
                    lines[m.module_path] = (src / m.module_path).read_text().splitlines()
                return _site_key(m.module_path, m.operator_name,
                                 lines[m.module_path][m.start_pos[0] - 1], m.start_pos[1])

            byid = {it.job_id: it for it in items}
            avoided = [j for j in wanted if old and key(byid[j]) in old]
            sites = len(wanted)
            wanted = [j for j in wanted if j not in set(avoided)]
            rng = random.Random(seed)
            chosen = set(rng.sample(wanted, sample)) if 0 < sample < len(wanted) else set(wanted)
            skip = [it.job_id for it in items if it.job_id not in chosen]
            db.set_multiple_results(skip, WorkResult(output="not drawn",
                                                     worker_outcome=WorkerOutcome.SKIPPED))
        (workdir / f"{name}.meta.json").write_text(json.dumps(
            {"baseline_seconds": base_s, "timeout": timeout, "sites": sites,
             "avoided": len(avoided), "drawn": len(chosen), "seed": seed, "tests": mod["tests"],
             "files": mod["files"]}))
    meta = json.loads((workdir / f"{name}.meta.json").read_text())
    t0 = time.perf_counter()
    done = subprocess.run(["nice", "-n", "10", sys.executable, str(Path(__file__).resolve()),
                           "--exec", str(cfg), str(session), "--max-seconds",
                           str(max_seconds)],
                          cwd=src, env=env)
    if done.returncode != 0:
        raise SystemExit(f"{name}: executing the mutants failed ({done.returncode})")
    wall = time.perf_counter() - t0
    killed, survived, other = 0, [], 0
    with use_db(str(session), WorkDB.Mode.open) as db:
        pending = db.num_work_items - db.num_results
        for item, res in db.completed_work_items:
            if res.worker_outcome == WorkerOutcome.SKIPPED:
                continue
            if res.test_outcome == TestOutcome.KILLED:
                killed += 1
            elif res.test_outcome == TestOutcome.SURVIVED:
                m = item.mutations[0]
                survived.append({"job": item.job_id, "file": str(m.module_path),
                                 "line": m.start_pos[0], "operator": m.operator_name,
                                 "diff": res.diff})
            else:
                other += 1  # incompetent: the mutant does not import or run
    n = killed + len(survived)
    lo, hi = wilson(killed, n)
    out = {"module": name, **meta, "killed": killed, "survived": len(survived),
           "incompetent": other, "pending": pending, "score": killed / n if n else None,
           "wilson95": [lo, hi],
           "exec_seconds": wall, "survivors": survived}
    (workdir / f"{name}.json").write_text(json.dumps(out, indent=1))
    return out


def recheck(name: str, mod: dict, src: Path, workdir: Path) -> dict:
    """Run a finished session's survivors again, on another commit (``src``).

    Each survivor's diff is applied to the copy with ``patch`` (line offsets allowed),
    the module's tests run (timeout of the session), and the copy restored. A survivor
    the tests now fail is killed by a test written after the session.

    Parameters
    ----------
    name : str
        Module key.
    mod : dict
        Its ``files`` and ``tests`` (the current list).
    src : Path
        Source copy of the commit to check.
    workdir : Path
        Work directory holding ``<name>.json``.

    Returns
    -------
    dict
        ``killed``, ``survived`` (job ids) and ``not_applicable`` (the code changed).
    """
    res = json.loads((workdir / f"{name}.json").read_text())
    env = _env(src, workdir)
    cmd = f"{sys.executable} -m pytest -x -q -p no:cacheprovider {' '.join(mod['tests'])}"
    out = {"killed": [], "survived": [], "not_applicable": []}
    base = subprocess.run(["nice", "-n", "10", *cmd.split()], cwd=src, env=env,
                          capture_output=True, text=True)
    if base.returncode != 0:  # a failing test would count every survivor as killed
        raise SystemExit(f"{name}: the unmutated tests fail on this commit:\n"
                         f"{base.stdout[-2000:]}")
    for sv in res["survivors"]:
        diff = sv["diff"].split("--- mutation diff ---\n", 1)[-1]
        ok = subprocess.run(["patch", "-p1", "--forward", "--silent", "-r", "-"], cwd=src,
                            input=diff, text=True, capture_output=True)
        if ok.returncode != 0:
            out["not_applicable"].append(sv["job"])
            continue
        try:
            run = subprocess.run(["nice", "-n", "10", *cmd.split()], cwd=src, env=env,
                                 capture_output=True, timeout=res["timeout"])
            killed = run.returncode != 0
        except subprocess.TimeoutExpired:
            killed = True
        finally:
            subprocess.run(["patch", "-p1", "-R", "--silent", "-r", "-"], cwd=src,
                           input=diff, text=True, check=True, capture_output=True)
        out["killed" if killed else "survived"].append(sv["job"])
        print(f"{name} {sv['job'][:8]} {sv['file']}:{sv['line']} "
              f"{'killed' if killed else 'survives'}", flush=True)
    (workdir / f"{name}.recheck.json").write_text(json.dumps(out, indent=1))
    return out


def execute(cfg: str, session: str, max_seconds: float) -> None:
    """Run the pending mutants of a session one by one, stopping after ``max_seconds``.

    Like ``cosmic-ray exec`` with the local distributor, but it stops between two mutants
    once the time is up (the mutated file is restored after each one), so a long
    session runs in short chunks.

    Parameters
    ----------
    cfg : str
        The session's cosmic-ray configuration file.
    session : str
        Its work database.
    max_seconds : float
        Stop starting new mutants after this long (0: run all).
    """
    from cosmic_ray.config import load_config
    from cosmic_ray.mutating import mutate_and_test
    from cosmic_ray.work_db import WorkDB, use_db

    config = load_config(cfg)
    t0 = time.perf_counter()
    with use_db(session, WorkDB.Mode.open) as db:
        for item in list(db.pending_work_items):
            if max_seconds > 0 and time.perf_counter() - t0 > max_seconds:
                break
            res = mutate_and_test(item.mutations, config.test_command, config.timeout)
            db.set_result(item.job_id, res)


def main(argv: list[str] | None = None) -> int:
    """Run the mutation score of the chosen modules and print the table.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments.

    Returns
    -------
    int
        0.
    """
    spec = tomllib.loads(SPEC.read_text())
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modules", default=",".join(spec["modules"]))
    ap.add_argument("--sample", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workdir", default=str(ROOT / "build" / "mutants"))
    ap.add_argument("--commit", default="HEAD")
    ap.add_argument("--max-seconds", type=float, default=0.0,
                    help="stop each module's execution after this long (continue later)")
    ap.add_argument("--avoid", action="append", default=[], metavar="DIR",
                    help="leave out of the draw the mutants drawn by the sessions in DIR")
    ap.add_argument("--recheck", action="store_true",
                    help="run the survivors of finished sessions again on --commit")
    ap.add_argument("--exec", nargs=2, metavar=("CONFIG", "SESSION"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.exec:
        execute(*args.exec, args.max_seconds)
        return 0
    workdir = Path(args.workdir).resolve()
    workdir.mkdir(parents=True, exist_ok=True)
    src = stable_copy(args.commit, workdir)
    if args.recheck:
        for name in args.modules.split(","):
            r = recheck(name, spec["modules"][name], src, workdir)
            print(f"{name}: {len(r['killed'])} killed now, {len(r['survived'])} survive, "
                  f"{len(r['not_applicable'])} no longer apply")
        return 0
    rows = []
    for name in args.modules.split(","):
        r = run_module(name, spec["modules"][name], spec["operators"], src, workdir,
                       args.sample, args.seed, args.max_seconds,
                       [Path(d).resolve() for d in args.avoid])
        rows.append(r)
        lo, hi = r["wilson95"]
        print(f"{name}: {r['killed']}/{r['killed'] + r['survived']} killed "
              f"({100 * (r['score'] or 0):.0f} %, 95 % CI {100 * lo:.0f}-{100 * hi:.0f} %) of "
              f"{r['drawn']} drawn from {r['sites']} sites, {r['incompetent']} incompetent, "
              f"{r['pending']} pending",
              flush=True)
    print("\n| module | sites | drawn | killed | survived | score | 95 % interval |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for r in rows:
        lo, hi = r["wilson95"]
        print(f"| {r['module']} | {r['sites']} | {r['drawn']} | {r['killed']} | "
              f"{r['survived']} | {100 * (r['score'] or 0):.0f} % | "
              f"{100 * lo:.0f}-{100 * hi:.0f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
