"""Study 08: uncertainty of the truck's ride and damage, and the bands checked against the leaf stack.

Question
    How far do the truck's ride (a_w, vibration total value), hanger loads (damage-equivalent loads),
    peak leaf stress and damage sums spread when its springs' parameters are uncertain and when the
    force law is chosen among those that fit the springs' records, which share of the spread does
    each source carry, and does the total 5–95 % band hold the truth, the leaf stack itself, on at
    least 85 % of roads × metrics?

Source
    The uncertainty rung (``exleaf.experiments.uncertainty``, campaign ``campaigns/uncertainty.toml``)
    and its check on one corner of the truck (``exleaf.experiments.uncertainty_leafstack``, campaign
    ``campaigns/uncertainty_leafstack.toml``); the bands of ``exleaf.analysis.spread``; the numbers of
    the page from ``exleaf.experiments.uncertainty_study``.

Method
    1. Parameter draws: both springs' EPLS parameters (fixed loaded length) from the campaigns'
       covariance (``covariance = "records"``: the fit's autocorrelation-consistent covariance on the
       identification record plus the spread of the parameters fitted to the spring's other records,
       ``exleaf.fit.covariance``, ``exleaf.fit.record_spread``), each draw a run per road.
    2. Law choice: EPLS at a fixed and a continuous loaded length, Masing and Fancher at their
       nominal parameters, each admitted when its fit NRMSE on the springs' records is at most 5 %.
    3. Bands per road and metric: the draws' (parameters), the laws' (law choice) and the total (every
       law carrying the draws' deviations); each source's share of the summed variance.
    4. Coverage: the reference inside the total band, counted over roads × metrics against 85 %; for
       the truck the reference is continuous-length EPLS (left out of the band), for the corner the
       leaf stack under the corner's sprung mass; the corner's connectors carry the leaves' mass
       (``exleaf.geometry.leaf_mass``: consistent mass on seat and chassis from the seat-loaded
       beam's shape), driven by the seat acceleration the leaf stack's solver applies.
    5. A held-out check (``campaigns/uncertainty_leafstack_heldout.toml``): the corner's campaign on a
       later window of the same drives (from 10 s), not looked at while the corner was built.
    6. The campaigns run through the campaign API on the local pool, resumable, into this folder.

Outputs (``results/uncertainty/``)
    ``uncertainty_truck.png``, ``uncertainty_leafstack.png`` (the reports' figures), ``truck_widths.csv``,
    ``leafstack_widths.csv``, ``leafstack_heldout_widths.csv``, ``metrics.json``, ``README.md``; the campaigns'
    folders ``campaign_truck/``, ``campaign_leafstack/`` and ``campaign_leafstack_heldout/`` (runs, ``runs.csv``,
    band and coverage files, HTML report).
"""

from pathlib import Path

from exleaf.experiments.uncertainty_study import NEEDS_WHY, Config, run
from exleaf.studykit.pages import StudyOutput, doc_markdown, markdown_table, run_main, study_args, study_notes
from exleaf.studykit.uncertainty import band_table, campaign_durations, coverage_matrix, figure, heldout_table, run_campaigns, verdict, widths_table

PAGE = Path(__file__).parent / "pages" / "08_uncertainty.md"


def options(p):
    p.add_argument("--workers", type=int, help="worker processes of the campaigns' local pool (default: all cores)")
    p.add_argument("--rerun", action="store_true", help="run the campaigns from scratch (default: reuse finished runs)")


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv, data_unused=NEEDS_WHY, extra=options)
    out = StudyOutput("uncertainty", args.out)
    campaigns = run_campaigns(out.folder, args.workers, args.rerun)
    result = run(Config(**{name: str(c["folder"]) for name, c in campaigns.items()}))
    m = dict(result.metrics, campaigns={k: {"runs": v["runs"], "wall_time_s": v["wall_time_s"]} for k, v in campaigns.items()})
    out.write_csv(result.tables["leafstack_heldout_widths"], "leafstack_heldout_widths.csv")
    for name in ("truck", "leafstack"):
        out.write_csv(result.tables[f"{name}_widths"], f"{name}_widths.csv")
        out.save_figure(figure(name, campaigns[name]["folder"], result.tables[name]), f"uncertainty_{name}.png")
    out.write_metrics(m)
    out.write_page(page(m, result.tables), notes=study_notes(__file__))
    for line in targets(m):
        print(line)
    print(f"wrote {out.folder}")
    return 0


def targets(m):
    held = f"Leaf stack, held out ({campaign_durations()['leafstack_heldout']} into each drive, a window not looked at while the corner was built):"
    return [verdict("Leaf stack (the truck's rear corner):", m["leafstack"]["coverage"]),
            verdict(held, m["leafstack_heldout"]["coverage"]),
            verdict("Truck, continuous-length EPLS (another fitted law, not the truth):", m["truck"]["coverage"])]


def per_road(bands, reference):
    return "\n\n".join(f"{road}:\n\n{markdown_table(band_table(bands, road, reference))}" for road in dict.fromkeys(bands["road"]))


def pct(v, signed=False):
    return f"{100 * v:+.1f} %" if signed else f"{100 * v:.0f} %"


def leafstack_notes(s):
    lines = [f"The leaf stack's deviation from the total band's median: {pct(s['deviation']['median_abs'], True)[1:]} "
             f"in the median case (absolute), from {pct(s['deviation']['min'], True)} to {pct(s['deviation']['max'], True)}; "
             f"the total band is {100 * s['width_total']['median']:.1f} % of its median wide in the median case "
             f"(at most {100 * s['width_total']['max']:.1f} %)."]
    if s["without_law"]:
        lines.append("How much the check rests on each law: the share inside without it in the band, "
                     + ", ".join(f"{pct(v)} without {law}" for law, v in s["without_law"].items()) + ".")
    return "\n\n".join(lines)


def side(x):
    return "at or above" if x["coverage"]["met"] else "below"


def generalises(m):
    t, s, h = m["truck"], m["leafstack"], m["leafstack_heldout"]
    holds = h["coverage"]["met"] == s["coverage"]["met"]
    law_first = [x["share_parameters"]["median"] < 0.5 for x in (t, s)]
    dominant = ["the choice of law" if f else "the parameters" for f in law_first]
    narrow = s["coverage"]["share_parameters"] < s["coverage"]["target"]
    return "\n".join([
        f"- Which source dominates: {dominant[0]} on the truck (the parameters' median share of the variance "
        f"{pct(t['share_parameters']['median'])}, largest {pct(t['share_parameters']['max'])}) and {dominant[1]} on "
        f"the leaf-stack corner (median {pct(s['share_parameters']['median'])})."
        + (" Laws that each fit the same records within 5 % NRMSE still differ in the small cycles around the static "
           "load, and that difference reaches ride and loads: the choice of law is the first uncertainty to state."
           if all(law_first) else ""),
        f"- The parameter band alone holds the leaf stack on {pct(s['coverage']['share_parameters'])} of the roads × "
        f"metrics, the total band on {pct(s['coverage']['share'])}"
        + (": even with the spread over the spring's other records the parameter band alone is too narrow, because "
           "the laws' model error is larger than what fits to different records of the same spring disagree on."
           if narrow else "."),
        f"- Held out: on a later window of the same roads, not looked at while the corner was built, the leaf stack lies "
        f"inside the total band on {pct(h['coverage']['share'])} of the roads × metrics against {pct(s['coverage']['share'])} on "
        f"the first seconds (median deviation {pct(h['deviation']['median_abs'], True)[1:]} against "
        f"{pct(s['deviation']['median_abs'], True)[1:]}, median band width {100 * h['width_total']['median']:.1f} % against "
        f"{100 * s['width_total']['median']:.1f} %): "
        + f"the coverage lies {'on the same side' if holds else 'on the other side'} of the {pct(h['coverage']['target'])} "
        + f"mark {'as' if holds else 'than'} on the first seconds ({side(h)} against {side(s)})"
        + (", so it carries over to road not looked at." if holds else "."),
        "- The method: two sources in one campaign each, their shares, and a reference left out of the band; the "
        "campaign files take more draws, roads or laws without code, and run on a Dask cluster (`--scheduler`).",
    ])


def does_not(m, durations):
    t, s = m["truck"], m["leafstack"]
    inertia = max(((v["rms"], v["of_seat_force_del"], road, v.get("connector", 0.0)) for road, v in s["leaf_inertia"].items()), default=None)
    return "\n".join([
        f"- The numbers belong to this truck (`data/vehicle/truck_4x2.json`), its two springs as fitted to the leaf-stack "
        f"records, {len(t['roads'])} roads of {durations['truck']} and {t['draws']} draws for the truck, "
        f"{len(s['roads'])} roads of {durations['leafstack']} and {s['draws']} draws for the corner: 5–95 % quantiles "
        f"of so few draws and {len(s['laws_in_band'])} laws are coarse.",
        f"- The truck's coverage ({pct(t['coverage']['share'])}) is against another fitted law: it measures how the laws "
        f"agree, not whether the band holds the truth (with the other laws as the reference in turn: "
        + ", ".join(f"{law} {pct(v)}" for law, v in t["by_reference"].items() if law != t["reference"]) + ").",
        "- The leaf-stack check is one corner in heave, without tyre or damper (the stack's seat is driven), so pitch, "
        "roll, tyre and damper are not checked; the seat force there carries the leaves' own inertia, which the "
        "corner's connectors carry as the leaves' mass lumped on seat and chassis (beam theory, no leaf modes)"
        + (f" (the seat force's imbalance with both hangers' vertical forces, rms: up to {inertia[0] / 1e3:.2f} kN in the "
           f"leaf stack, {pct(inertia[1])} of its seat force's DEL, on {inertia[2]}"
           + (f"; {inertia[3] / 1e3:.2f} kN in EPLS" if inertia[3] else "") + ")" if inertia else "")
        + ", both driven by the seat acceleration the leaf stack's solver applies (above about 20 Hz larger than "
        "the road's own: a property of the reference's integration).",
    ])


def page(m, tables):
    t, s = m["truck"], m["leafstack"]
    durations = campaign_durations()
    window = {name: (tables[name], tables[f"{name}_relative"]) for name in ("leafstack", "leafstack_heldout")}
    values = dict(
        doc=doc_markdown(__doc__), targets="\n".join(targets(m)),
        truck_runs=m["campaigns"]["truck"]["runs"], truck_draws=t["draws"], truck_laws=", ".join(t["laws_in_band"] + [t["reference"]]),
        truck_roads=", ".join(t["roads"]), truck_duration=durations["truck"], truck_tables=per_road(tables["truck"], f"{t['reference']} (reference)"),
        truck_widths=markdown_table(widths_table(tables["truck_widths"])), leafstack_widths=markdown_table(widths_table(tables["leafstack_widths"])),
        leafstack_runs=m["campaigns"]["leafstack"]["runs"], leafstack_draws=s["draws"], leafstack_laws=", ".join(s["laws_in_band"]),
        leafstack_roads=", ".join(s["roads"]), leafstack_duration=durations["leafstack"],
        leafstack_matrix=markdown_table(coverage_matrix(*window["leafstack"])),
        leafstack_notes=leafstack_notes(s), leafstack_tables=per_road(tables["leafstack"], "leaf stack"),
        heldout_runs=m["campaigns"]["leafstack_heldout"]["runs"], heldout_window=durations["leafstack_heldout"],
        heldout_matrix=markdown_table(coverage_matrix(*window["leafstack_heldout"])),
        heldout_compare=markdown_table(heldout_table(window["leafstack"], window["leafstack_heldout"])),
        generalises=generalises(m), does_not=does_not(m, durations),
    )
    return PAGE.read_text().format(**values)


if __name__ == "__main__":
    run_main(main)
