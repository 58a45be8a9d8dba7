"""``exleaf studies [--data DIR] [--out DIR] [--only NAME ...] [--all] [-q]``: run the validation ladder.

With ``--data`` the folder is checked before any study runs (:mod:`exleaf.studykit.needs`): the
studies it serves run, each other one is listed with the files it would need; a study named by
``--only`` that it cannot serve, or a folder that serves none, is one line (exit status 2); every
record read must be readable and plausible (:mod:`exleaf.analysis.record_checks`).  A
user's results go to ``results-<folder name>/`` (or ``--out``), never over the committed
``results/``.  Progress goes to stderr (``-q``: none); stdout gets the results page's path.
Every run records its environment in ``<results>/provenance.json``
(:mod:`exleaf.reproduce.provenance`).

``exleaf studies --check [--against DIR] [--strict] [--rel-tol R] [--abs-tol A]`` regenerates the
results into a temporary folder (or ``--out``), or takes the results folder ``--against``, and
compares it with the committed ``results/`` (:mod:`exleaf.reproduce.compare`): exit status 1 when
a verdict changed (with ``--strict`` also when a number moved beyond its tolerance).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from ..errors import ExleafError
from ..io import check_output_folder
from ..paths import repo_root, results_dir, shown_path, studies_dir
from ..reproduce.compare import ABSOLUTE_TOLERANCE, RELATIVE_TOLERANCE

#: Thread-count variables of the BLAS libraries numpy may use (set to 1 for the studies unless
#: the user set them).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: Studies that regenerate committed reference data; run only with ``--all`` or ``--only``.
NOT_BY_DEFAULT = {"00_rig_data"}
#: The ladder's campaign: every model on every record of the spring-only rung, as a table.
LADDER_CAMPAIGN = "campaigns/spring_only.toml"


def register(sub) -> None:
    p = sub.add_parser(
        "studies",
        help="run the study scripts and regenerate results/",
        description="Run studies/NN_*.py in order; each writes results/<study>/. "
        "Then regenerate results/README.md. With --data the studies read "
        "your records and write results-<folder name>/ instead.",
    )
    p.add_argument("--data", help="folder with your own records, named as in data/rig/ (checked before any study runs)")
    p.add_argument("--out", help="results folder (default: results/, or results-<data folder name>/ with --data)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="run only these studies (file stem or its prefix)")
    p.add_argument("--all", action="store_true", help="also regenerate the reference data (slow)")
    p.add_argument("--list", action="store_true", help="list the studies and exit")
    p.add_argument("--no-campaign", action="store_true", help=f"skip the ladder campaign ({LADDER_CAMPAIGN} -> results/campaign_spring_only)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.add_argument(
        "--check",
        action="store_true",
        help="regenerate the results into a temporary folder (or --out) and compare them with "
        "the committed results/: verdicts and every number of every metrics.json; "
        "exit status 1 when a verdict changed",
    )
    p.add_argument("--against", metavar="DIR", help="with --check: compare this existing results folder instead of rerunning the studies")
    p.add_argument("--strict", action="store_true", help="with --check: also exit 1 when a number moved beyond its tolerance")
    p.add_argument(
        "--rel-tol",
        type=float,
        default=RELATIVE_TOLERANCE,
        metavar="R",
        help=f"with --check: relative tolerance of a number (default {RELATIVE_TOLERANCE:g})",
    )
    p.add_argument(
        "--abs-tol",
        type=float,
        default=ABSOLUTE_TOLERANCE,
        metavar="A",
        help=f"with --check: absolute floor, below which a difference never counts (default {ABSOLUTE_TOLERANCE:g})",
    )
    p.add_argument(
        "--accept-unusual", action="store_true", help="with --data: take records that look like mm, kN or compression positive as they are"
    )
    p.set_defaults(func=run)


def _select(args):
    scripts = sorted(studies_dir().glob("[0-9][0-9]_*.py"))
    if not scripts:
        raise ExleafError(f"no studies found in {studies_dir()}")
    if args.only:
        chosen = [s for s in scripts if any(s.stem == n or s.stem.startswith(n) for n in args.only)]
        unknown = [n for n in args.only if not any(s.stem == n or s.stem.startswith(n) for s in scripts)]
        if unknown:
            raise ExleafError(f"unknown study {', '.join(unknown)}; known: {', '.join(s.stem for s in scripts)}")
        return chosen
    return [s for s in scripts if args.all or s.stem not in NOT_BY_DEFAULT]


def records_read(study: str) -> list[str]:
    """Names (without ``.csv``) of the records study ``study`` must find in a ``--data`` folder:
    its declaration (:func:`exleaf.studykit.needs.needs_of`), every alternative group included."""
    from ..studykit.needs import needs_of

    needs = needs_of(studies_dir() / f"{study}.py")
    return list(dict.fromkeys([*needs.all, *(n for group in needs.any for n in group)]))


def output_folder(args) -> Path:
    """Where the results go: ``--out``, else ``results-<data folder name>`` in the current folder
    with ``--data``, else ``results/``; a user's results never go to the committed ``results/``."""
    committed = (repo_root() / "results").resolve()
    if args.out:
        out = Path(args.out).resolve()
    elif args.data:
        out = (Path.cwd() / f"results-{Path(args.data).resolve().name}").resolve()
    else:
        return results_dir()
    if args.data and out == committed:
        raise ExleafError(f"--out {args.out}: the committed results/ holds the built-in data's results; choose another folder")
    return check_output_folder(out)


def _run_ladder_campaign(results: Path, say) -> bool:
    """Run the spring-only ladder as a campaign (resumable: finished runs are skipped)."""
    from ..campaign.runner import run_campaign

    say(f"== campaign {LADDER_CAMPAIGN}")
    t0 = time.perf_counter()
    try:
        result = run_campaign(repo_root() / LADDER_CAMPAIGN, folder=results / "campaign_spring_only", progress=False, scaling=[])
    except ExleafError as e:
        say(f"   campaign: FAILED ({e})")
        return False
    say(f"   campaign: {result['runs']} runs, {result['failed']} failed, in {time.perf_counter() - t0:.1f} s")
    return result["failed"] == 0


def _run_studies(args, scripts, results: Path, say) -> list[str]:
    """Run ``scripts`` (and the ladder campaign) into ``results``, record the provenance, write the
    front page; the names of the failed studies."""
    from ..reproduce.provenance import collect, write_provenance
    from ..studykit.report import write_results_page

    env = dict(os.environ, EXLEAF_RESULTS=str(results))
    # one BLAS thread: a threaded BLAS sums in a varying order, which moved the recurrent
    # networks' five-seed errors by 2e-5 between reruns on the same data (the tree got dirty)
    for name in BLAS_THREAD_VARIABLES:
        env.setdefault(name, "1")
    provenance = collect(repo_root(), env)  # before the run: the commit that runs
    failed = []
    for i, script in enumerate(scripts, 1):
        cmd = [sys.executable, str(script)]
        if args.data:
            cmd += ["--data", str(Path(args.data).resolve())]
        say(f"== [{i}/{len(scripts)}] {script.stem}")
        t0 = time.perf_counter()
        # a study's own lines are progress too: to stderr, or nowhere with -q
        rc = subprocess.call(cmd, cwd=repo_root(), env=env, stdout=subprocess.DEVNULL if args.quiet else 2)
        say(f"   {script.stem}: {'ok' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - t0:.1f} s")
        if rc != 0:
            failed.append(script.stem)
    if not (args.no_campaign or args.only or args.data):
        if not _run_ladder_campaign(results, say):
            failed.append("campaign")
    if results.is_dir():
        write_provenance(results, provenance)
        print(f"results page: {write_results_page(results)}")
    return failed


def _report_failed(failed: list[str]) -> None:
    print(f"exleaf: error: {len(failed)} stud{'y' if len(failed) == 1 else 'ies'} failed: {', '.join(failed)}", file=sys.stderr)


def _check_options(args) -> None:
    """Refuse the options that ``--check`` cannot take, and those that need it."""
    if not args.check:
        used = [
            o
            for o, v in (
                ("--against", args.against),
                ("--strict", args.strict),
                ("--rel-tol", args.rel_tol != RELATIVE_TOLERANCE),
                ("--abs-tol", args.abs_tol != ABSOLUTE_TOLERANCE),
            )
            if v
        ]
        if used:
            raise ExleafError(f"{', '.join(used)} only with --check")
        return
    if args.data:
        raise ExleafError("--check compares with the committed results/ of the built-in data; drop --data")
    if args.against and (args.out or args.only or args.all):
        raise ExleafError("--check --against DIR compares an existing folder: --out, --only and --all do not apply")
    if args.against and not Path(args.against).is_dir():
        raise ExleafError(f"--against {args.against}: no such folder")
    if args.out and Path(args.out).resolve() == (repo_root() / "results").resolve():
        raise ExleafError(f"--out {args.out}: --check compares with the committed results/; choose another folder")


def run_check(args, scripts, say) -> int:
    """``--check``: regenerate (or take ``--against``) and compare with the committed results."""
    import tempfile

    from ..reproduce.compare import Tolerance, compare_results
    from ..reproduce.provenance import describe, read_provenance

    tolerance = Tolerance(args.rel_tol, args.abs_tol)
    committed = repo_root() / "results"
    if not committed.is_dir():
        raise ExleafError(f"no committed results to check against: {committed}")
    failed, only = [], None
    with tempfile.TemporaryDirectory(prefix="exleaf-check-") as tmp:
        if args.against:
            new = Path(args.against).resolve()
        else:
            new = check_output_folder(Path(args.out).resolve()) if args.out else Path(tmp) / "results"
            say(f"results go to {new}")
            failed = _run_studies(args, scripts, new, say)
            # the folders the chosen studies wrote (not the rig data's without --all); a study
            # that fails is reported, and fails the check, on its own
            only = {p.name for p in new.iterdir() if p.is_dir()} if new.is_dir() else set()
        comparison = compare_results(committed, new, tolerance, studies_dir(), only)
        print(f"committed: {shown_path(committed)}: {describe(read_provenance(committed))}")
        print(f"new:       {shown_path(new) if args.against or args.out else 'regenerated'}: {describe(read_provenance(new))}")
        if args.only:
            print(f"compared only the folders the chosen studies wrote: {', '.join(sorted(only)) or 'none'}")
        print()
        print("\n".join(comparison.lines()))
    if failed:
        _report_failed(failed)
    return 1 if failed or comparison.failed(args.strict) else 0


def run(args) -> int:
    from ..studykit.needs import studies_for_folder

    _check_options(args)
    scripts = _select(args)
    if args.data:  # the studies the folder serves; a named one it cannot serve stops everything
        scripts, skipped = studies_for_folder(scripts, args.data, bool(args.only), args.accept_unusual)
        for stem, why in skipped.items():
            print(f"exleaf: skipped {stem}: {why}", file=sys.stderr)
    if args.list:
        for s in scripts:
            print(s.stem)
        return 0

    def say(line: str) -> None:
        if not args.quiet:
            print(line, file=sys.stderr, flush=True)

    if args.check:
        return run_check(args, scripts, say)
    results = output_folder(args)
    if results != results_dir():
        say(f"results go to {results}")
    failed = _run_studies(args, scripts, results, say)
    if failed:
        _report_failed(failed)
        return 1
    return 0
