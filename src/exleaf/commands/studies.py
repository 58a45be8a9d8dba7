"""``exleaf studies [--data DIR] [--only NAME ...] [--all]``: run the validation ladder."""

from __future__ import annotations

import subprocess
import sys
import time

from ..errors import ExleafError
from ..paths import repo_root, results_dir, studies_dir
from ..report import write_results_page

#: Studies that regenerate committed reference data; run only with ``--all`` or ``--only``.
NOT_BY_DEFAULT = {"00_rig_data"}
#: The ladder's campaign: every model on every record of the spring-only rung, as a table.
LADDER_CAMPAIGN = "campaigns/spring_only.toml"


def register(sub) -> None:
    p = sub.add_parser("studies", help="run the study scripts and regenerate results/",
                       description="Run studies/NN_*.py in order; each writes results/<study>/. "
                                   "Then regenerate results/README.md.")
    p.add_argument("--data", help="folder with your own records, named as in data/rig/")
    p.add_argument("--only", nargs="+", metavar="NAME", help="run only these studies (file stem or its prefix)")
    p.add_argument("--all", action="store_true", help="also regenerate the reference data (slow)")
    p.add_argument("--list", action="store_true", help="list the studies and exit")
    p.add_argument("--no-campaign", action="store_true",
                   help=f"skip the ladder campaign ({LADDER_CAMPAIGN} -> results/campaign_spring_only)")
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


def _run_ladder_campaign() -> bool:
    """Run the spring-only ladder as a campaign (resumable: finished runs are skipped)."""
    from ..campaign.runner import run_campaign

    print(f"== campaign {LADDER_CAMPAIGN}", flush=True)
    t0 = time.perf_counter()
    try:
        result = run_campaign(repo_root() / LADDER_CAMPAIGN, folder=results_dir() / "campaign_spring_only",
                              progress=False, scaling=[])
    except ExleafError as e:
        print(f"   campaign: FAILED ({e})", flush=True)
        return False
    print(f"   campaign: {result['runs']} runs, {result['failed']} failed, in {time.perf_counter() - t0:.1f} s; "
          f"report {result['folder']}/report.html", flush=True)
    return result["failed"] == 0


def run(args) -> int:
    scripts = _select(args)
    if args.list:
        for s in scripts:
            print(s.stem)
        return 0
    failed = []
    for script in scripts:
        cmd = [sys.executable, str(script)]
        if args.data:
            cmd += ["--data", args.data]
        print(f"== {script.stem}", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call(cmd, cwd=repo_root())
        print(f"   {script.stem}: {'ok' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - t0:.1f} s",
              flush=True)
        if rc != 0:
            failed.append(script.stem)
    if not (args.no_campaign or args.only or args.data):
        if not _run_ladder_campaign():
            failed.append("campaign")
    results = results_dir()
    if results.is_dir():
        print(f"results page: {write_results_page(results)}")
    if failed:
        print(f"exleaf: error: {len(failed)} stud{'y' if len(failed) == 1 else 'ies'} failed: {', '.join(failed)}",
              file=sys.stderr)
        return 1
    return 0
