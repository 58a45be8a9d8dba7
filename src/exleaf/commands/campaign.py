"""``exleaf campaign run CAMPAIGN.toml``, ``exleaf campaign report RESULTS_DIR``, ``exleaf campaign stages``."""

from __future__ import annotations

from ..errors import ExleafError
from ..io import check_output_folder


def _counts(text: str):
    try:
        counts = [int(v) for v in text.split(",")]
    except ValueError:
        raise ExleafError(f"--scaling takes worker counts like '1,2', got {text!r}") from None
    if not counts or min(counts) < 1:
        raise ExleafError(f"--scaling takes worker counts >= 1, got {text!r}")
    return counts


def register(sub) -> None:
    p = sub.add_parser(
        "campaign",
        help="run a validation campaign file and report on it",
        description="Validation campaigns: many models x springs x layouts x signals x parameters, run in parallel, resumable, with a report.",
    )
    csub = p.add_subparsers(dest="campaign_command", metavar="ACTION")
    csub.required = True
    r = csub.add_parser(
        "run",
        help="validate, execute (resuming) and report a campaign",
        description="Validate CAMPAIGN.toml (errors name the line), expand it to runs, "
        "execute those without a result in RESULTS_DIR, write runs.csv, the "
        "figures, report.html and summary.md. Exit status 1 when a run "
        "failed (runs.csv says why), 2 when the campaign file is wrong.",
    )
    r.add_argument("campaign", help="campaign file (TOML)")
    r.add_argument("-o", "--output", help="results folder (default: campaign-results/<name>)")
    r.add_argument("--workers", type=int, help="worker processes (default: all cores)")
    r.add_argument("--scheduler", metavar="ADDR", help="run on a Dask cluster: a scheduler address, or 'local' for a local cluster")
    r.add_argument("--retry-failed", action="store_true", help="run the failed runs again")
    r.add_argument("--scaling", metavar="N,M", help="measure runs/minute at these worker counts (default: the campaign's 'scaling')")
    r.add_argument("-q", "--quiet", "--no-progress", dest="quiet", action="store_true", help="no progress bar on stderr")
    r.add_argument("--check", action="store_true", help="only validate and count the runs")
    r.add_argument("--accept-unusual", action="store_true", help="run on records that look like mm, kN or compression positive (refused by default)")
    r.set_defaults(func=run)
    rep = csub.add_parser("report", help="(re)write report.html and summary.md of a results folder")
    rep.add_argument("results", help="results folder of a campaign")
    rep.add_argument(
        "--screenshot",
        metavar="PNG",
        nargs="?",
        const="report.png",
        help="also look at report.html in headless Chromium (1280 px wide) and save the page as PNG (default: report.png in the results folder)",
    )
    rep.set_defaults(func=report)
    st = csub.add_parser(
        "stages",
        help="list the stages a campaign can run, one name a line",
        description="The registered stages, one per rung of the validation ladder, in "
        "ladder order; --verbose adds each one's options and description.",
    )
    st.add_argument("-v", "--verbose", action="store_true", help="also the options and a description")
    st.set_defaults(func=stages)


def run(args) -> int:
    from ..campaign import expand, load_campaign, run_campaign

    if args.check:
        plan = expand(load_campaign(args.campaign))
        tasks = {}
        for r in plan.runs:
            tasks[r.task] = tasks.get(r.task, 0) + 1
        print(f"{args.campaign}: valid, {len(plan.runs)} runs (" + ", ".join(f"{n} {t}" for t, n in tasks.items()) + ")")
        return 0
    scaling = _counts(args.scaling) if args.scaling else None
    if args.output:
        check_output_folder(args.output)
    out = run_campaign(
        args.campaign,
        args.output,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=not args.quiet,
        retry_failed=args.retry_failed,
        scaling=scaling,
        accept_unusual=args.accept_unusual,
    )
    s = out["session"]
    rate = f", {s['runs_per_minute']:.1f} runs/min" if s["runs_per_minute"] else ""
    print(
        f"{out['runs']} runs in {out['folder']}: {s['runs']} executed now ({s['failed']} failed) on "
        f"{s['executor']}{rate}, {s['skipped']} done before; {out['failed']} failed in all"
    )
    print(f"report: {out['folder'] / 'report.html'}, summary: {out['folder'] / 'summary.md'}")
    return 1 if out["failed"] else 0


def report(args) -> int:
    from pathlib import Path

    from ..campaign.report import screenshot_report, write_report

    files = write_report(Path(args.results))
    print(f"report: {files[0]}, summary: {files[1]}")
    if args.screenshot:
        target = Path(args.screenshot)
        print(
            f"screenshot: {screenshot_report(files[0], target if target.is_absolute() or target.parent != Path('.') else Path(args.results) / target)}"
        )
    return 0


def stages(args) -> int:
    from ..campaign.stages import STAGES

    for stage in STAGES.values():
        if not args.verbose:
            print(stage.name)
            continue
        options = (
            ", ".join(f"{n} = {'|'.join(allowed) if allowed else 'any'} (default {default})" for n, (allowed, default) in stage.options.items())
            or "no options"
        )
        print(f"{stage.name}: {stage.description}; {options}")
    return 0
