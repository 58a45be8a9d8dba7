"""``exleaf studies [--data DIR] [--out DIR] [--only NAME ...] [--all] [-q]``: run the validation ladder.

With ``--data`` the folder is checked before any study runs (:mod:`exleaf.studykit.needs`): the
studies it serves run, each other one is listed with the files it would need; a study named by
``--only`` that it cannot serve, or a folder that serves none, is one line (exit status 2); every
record read must be readable and plausible (:mod:`exleaf.analysis.record_checks`).  A
user's results go to ``results-<folder name>/`` (or ``--out``), never over the committed
``results/``.  Progress goes to stderr (``-q``: none); stdout gets the results page's path.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from ..errors import ExleafError
from ..io import check_output_folder
from ..paths import repo_root, results_dir, studies_dir

#: Thread-count variables of the BLAS libraries numpy may use (set to 1 for the studies unless
#: the user set them).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: Studies that regenerate committed reference data; run only with ``--all`` or ``--only``.
NOT_BY_DEFAULT = {"00_rig_data"}
#: The ladder's campaign: every model on every record of the spring-only rung, as a table.
LADDER_CAMPAIGN = "campaigns/spring_only.toml"


def register(sub) -> None:
    p = sub.add_parser("studies", help="run the study scripts and regenerate results/",
                       description="Run studies/NN_*.py in order; each writes results/<study>/. "
                                   "Then regenerate results/README.md. With --data the studies read "
                                   "your records and write results-<folder name>/ instead.")
    p.add_argument("--data", help="folder with your own records, named as in data/rig/ "
                                  "(checked before any study runs)")
    p.add_argument("--out", help="results folder (default: results/, or results-<data folder name>/ "
                                 "with --data)")
    p.add_argument("--only", nargs="+", metavar="NAME", help="run only these studies (file stem or its prefix)")
    p.add_argument("--all", action="store_true", help="also regenerate the reference data (slow)")
    p.add_argument("--list", action="store_true", help="list the studies and exit")
    p.add_argument("--no-campaign", action="store_true",
                   help=f"skip the ladder campaign ({LADDER_CAMPAIGN} -> results/campaign_spring_only)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--accept-unusual", action="store_true",
                   help="with --data: take records that look like mm, kN or compression positive as they are")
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
        raise ExleafError(f"--out {args.out}: the committed results/ holds the built-in data's results; "
                          "choose another folder")
    return check_output_folder(out)


def _run_ladder_campaign(results: Path, say) -> bool:
    """Run the spring-only ladder as a campaign (resumable: finished runs are skipped)."""
    from ..campaign.runner import run_campaign

    say(f"== campaign {LADDER_CAMPAIGN}")
    t0 = time.perf_counter()
    try:
        result = run_campaign(repo_root() / LADDER_CAMPAIGN, folder=results / "campaign_spring_only",
                              progress=False, scaling=[])
    except ExleafError as e:
        say(f"   campaign: FAILED ({e})")
        return False
    say(f"   campaign: {result['runs']} runs, {result['failed']} failed, in {time.perf_counter() - t0:.1f} s")
    return result["failed"] == 0


def run(args) -> int:
    from ..studykit.report import write_results_page

    from ..studykit.needs import studies_for_folder

    scripts = _select(args)
    if args.data:  # the studies the folder serves; a named one it cannot serve stops everything
        scripts, skipped = studies_for_folder(scripts, args.data, bool(args.only), args.accept_unusual)
        for stem, why in skipped.items():
            print(f"exleaf: skipped {stem}: {why}", file=sys.stderr)
    if args.list:
        for s in scripts:
            print(s.stem)
        return 0
    results = output_folder(args)

    def say(line: str) -> None:
        if not args.quiet:
            print(line, file=sys.stderr, flush=True)

    if results != results_dir():
        say(f"results go to {results}")
    env = dict(os.environ, EXLEAF_RESULTS=str(results))
    # one BLAS thread: a threaded BLAS sums in a varying order, which moved the recurrent
    # networks' five-seed errors by 2e-5 between reruns on the same data (the tree got dirty)
    for name in BLAS_THREAD_VARIABLES:
        env.setdefault(name, "1")
    failed = []
    for i, script in enumerate(scripts, 1):
        cmd = [sys.executable, str(script)]
        if args.data:
            cmd += ["--data", str(Path(args.data).resolve())]
        say(f"== [{i}/{len(scripts)}] {script.stem}")
        t0 = time.perf_counter()
        # a study's own lines are progress too: to stderr, or nowhere with -q
        rc = subprocess.call(cmd, cwd=repo_root(), env=env,
                             stdout=subprocess.DEVNULL if args.quiet else 2)
        say(f"   {script.stem}: {'ok' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - t0:.1f} s")
        if rc != 0:
            failed.append(script.stem)
    if not (args.no_campaign or args.only or args.data):
        if not _run_ladder_campaign(results, say):
            failed.append("campaign")
    if results.is_dir():
        print(f"results page: {write_results_page(results)}")
    if failed:
        print(f"exleaf: error: {len(failed)} stud{'y' if len(failed) == 1 else 'ies'} failed: {', '.join(failed)}",
              file=sys.stderr)
        return 1
    return 0
