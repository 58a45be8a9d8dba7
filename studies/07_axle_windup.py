"""Study 07: axle wind-up of the truck's leaf springs under braking and traction.

Question
    Braking and driving torque twist a solid axle about its lateral axis and wind its leaf
    springs up into an S, the load case where leaf springs misbehave (axle tramp, pinion angle
    change).  With the truck of study 06, how far do the axles wind up in a 0.5 g stop from
    60 km/h and a 0.2 g launch, with the springs' hysteresis, and what do the hangers carry?

Source
    Wind-up cases of the vehicle rung; the seed's EPLS law (``exleaf.descriptions.windup``); the leaf-stack rig
    (``exleaf.exudyn.leafstack``) turned at its clamp as the reference.

Method
    1. Wind-up law per spring: its identified vertical EPLS law (``data/params/<spring>_epls.json``)
       twice, a front half relieved and a rear half pressed on by the clamp's turn, both from
       the static deflection, their arms set so that small turns give the beam's stiffness
       (ratio of vertical and rotational seat compliances, layered leaves, rigid clamp).
    2. Cases: the axles' tyre forces of a 0.5 g stop from 60 km/h (brake force shared by the
       dynamic axle loads, 0.3 s ramps, released when the truck stands) and of a 0.2 g launch
       (all on the rear axle); seat torque = tyre force x wheel radius, half per spring.
    3. Each spring's wind-up angle: the axle's pitch inertia share on the wind-up connector
       (Exudyn, 1 ms steps), the chassis held.
    4. Hanger forces: the hanger split of the static seat force plus the pair that balances
       the couple, along the contact normals turned by the ends' turn and leaned by the hanger
       friction, each hanger's friction driven by its own end (the tyre force goes to the
       axle's guide: the springs rest on arc hangers).
    5. Check: each spring's leaf stack on its rig at the static deflection, its clamp turned
       quasi-statically through the cases' peak torques; the simplified model (3, 4, without
       inertia) under the torque and seat force the stack measured.

Outputs (``results/axle_windup/``)
    ``windup.png`` (angle, torque and hanger forces over time per case), ``stack_check.png``
    (simplified model against the leaf stack), ``cases.csv``, ``stack_check.csv``,
    ``metrics.json``, ``README.md``.
"""

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from exleaf.experiments.windup import Config, lifted_hangers, run
from exleaf.studykit.pages import SIGN_NOTE, StudyOutput, doc_markdown, markdown_table, study_args, study_notes


def main(argv=None) -> int:
    args = study_args(__doc__.splitlines()[0], argv, data_unused="it derives the load cases from the vehicle file")
    out = StudyOutput("axle_windup", args.out)
    result = run(Config())
    m = result.metrics
    table = pd.DataFrame([{"case": case, "axle": axle, **v} for case, per in m["cases"].items()
                          for axle, v in per.items() if isinstance(v, dict)])
    print(markdown_table(table))
    out.write_csv(table, "cases.csv")
    check = pd.DataFrame([{"axle": axle, **v} for axle, v in m["stack_check"].items()])
    out.write_csv(check, "stack_check.csv")
    figure({case: result.curves[case] for case in ("brake", "traction")}, out)
    stack_figure(result.curves["stack"], out)
    out.write_metrics(m)
    out.write_page(page(m, table, check), notes=study_notes(__file__))
    print(f"wrote {out.folder}")
    return 0


def figure(curves, out):
    fig, axes = plt.subplots(3, len(curves), figsize=(6.5 * len(curves), 8.5), sharex="col", squeeze=False)
    for j, (case, per) in enumerate(curves.items()):
        for axle, df in per.items():
            t = df["time"]
            axes[0][j].plot(t, np.degrees(df["angle"]), label=f"{axle} axle")
            axes[1][j].plot(t, df["spring_torque"] / 1e3, label=f"{axle}: spring")
            axes[1][j].plot(t, df["torque"] / 1e3, ls="--", lw=0.8, label=f"{axle}: applied")
            for key, ls in (("front_vertical", "-"), ("rear_vertical", ":"), ("front_longitudinal", "--"),
                            ("rear_longitudinal", "-.")):
                axes[2][j].plot(t, df[key] / 1e3, ls=ls, label=f"{axle}: {key.replace('_', ' ')}")
        axes[0][j].set_title(f"{case}")
        axes[2][j].set_xlabel("time [s]")
    for row, label in zip(axes, ("wind-up angle [°]\n(pinion angle change)", "seat torque per spring [kN·m]",
                                 "hanger force on the chassis\nper spring [kN]")):
        row[0].set_ylabel(label)
        for ax in row:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    out.save_figure(fig, "windup.png")


def stack_figure(curves, out):
    fig, axes = plt.subplots(3, len(curves), figsize=(6.5 * len(curves), 9.5), squeeze=False)
    for j, (axle, df) in enumerate(curves.items()):
        for who, ls in (("stack", "-"), ("model", "--")):
            label = "leaf stack" if who == "stack" else "simplified"
            axes[0][j].plot(np.degrees(df[f"{who}_angle"]), df["torque"] / 1e3, ls, marker=".", label=label)
            for row, side in ((1, "longitudinal"), (2, "vertical")):
                for hanger, colour in (("front", "C0"), ("rear", "C1")):
                    axes[row][j].plot(df["step"], df[f"{who}_{hanger}_{side}"] / 1e3, ls, color=colour,
                                      label=f"{hanger}: {label}")
        axes[0][j].set(title=f"{axle} spring", xlabel="wind-up angle [°]", ylabel="seat torque [kN·m]")
        axes[1][j].set(ylabel="longitudinal hanger force\non the chassis [kN]")
        axes[2][j].set(ylabel="vertical hanger force\non the chassis [kN]", xlabel="quasi-static load step")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    out.save_figure(fig, "stack_check.png")


def page(m, table, check):
    params = pd.DataFrame([{"axle": a, "k [N·m/rad]": p["k"], "k_L [N·m/rad]": p["k_L"], "k_UL [N·m/rad]": p["k_UL"],
                            "arms front, rear [m]": f"{p['arm_front']:.3f}, {p['arm_rear']:.3f}",
                            "beam / identified k_L": p["beam_over_identified_k_L"]}
                           for a, p in m["windup_law"].items()])
    sources = " ".join(f"{a}: {p['source']}." for a, p in m["windup_law"].items())
    return f"""# Study 07: axle wind-up

{doc_markdown(__doc__)}

## Wind-up laws

{markdown_table(params)}

Small-turn stiffnesses of the two halves (the vertical law's k, k_L, k_UL carried by the arms);
the last column compares the beam that sets the arms (layered leaves, rigid clamp) with the
loading rate identified on the leaf-stack records (a parabolic spring's leaves touch only at
their tips, which the layered beam does not model).  {sources}

## Cases

Angles in degrees (the pinion angle changes by the same), torques per spring [N·m], forces per
spring on the chassis [N]; the truck stands {m['cases']['brake']['stop_s']:.2f} s after the start. {SIGN_NOTE}

{markdown_table(table)}

- Wind-up under braking: the angle holds while the torque holds and springs back when the
  brake force drops, to a small residual turn (the halves' friction); inside the loop the
  spring is the solid beam, undamped here, so the swing the ramps leave goes on (the shock
  absorbers and tyres that would damp it are not in this model).
- Braking relieves each spring's front hanger and loads its rear one (the couple's pair); the
  longitudinal hanger forces move through the friction reversals at the hangers (here also at
  every cycle of the undamped swing).  Traction winds the rear axle the other way.
- Lift-off (columns `min_*_vertical`): {'; '.join(lifted_hangers(m['cases'])) or 'no hanger unloads in these cases'}
  (a hanger at zero force would let the spring lift off, which the split does not model).

## Against the leaf stack

![simplified wind-up model against the leaf stack](stack_check.png)

{markdown_table(check_table(m, check))}

NRMSE over the check's history (the cases' peak torques one after the other, ramps up, held,
down), against each leaf-stack channel's range; the simplified model gets the torque and
the vertical seat force the stack measured.

Target: the simplified model within 10 % NRMSE of the leaf stack on the
longitudinal hanger forces under seat torque.

{verdict(m)}

- The angle: beam theory's wind-up stiffness is close to the stack's (secant / k_θL), so none
  is identified from the stack.
- The longitudinal hanger forces need the hanger friction: without it ("frictionless") they
  miss by the size of the friction reversals, which wind-up drives at each hanger on its own
  (braking relieves the front end and presses the rear one on).  The three-link split this
  study first used (a front eye taking the axle's longitudinal force, none from the couple)
  is not these springs' mounting: they rest on arc hangers and the axle is guided.
- Energy: the stack's wind-up loop is about as wide at zero angle as at its ends (the
  leaves' friction, preloaded by the vertical load, slips in both directions); so is the two
  halves' loop.  An EPLS law of the angle alone (the vertical parameters times the compliance
  ratio, this study's first wind-up law) is a wedge through the origin: it dissipated less
  than half the multi-leaf stack's energy.
- At a fixed seat deflection the stack's seat force moves under wind-up (seat-force change
  columns): the couple redistributes the leaves' friction; the halves on different branches
  move it too, by less; the hanger split is given the stack's force.

## Limits

The stack is turned quasi-statically at a fixed deflection (the rig has no force control);
the half-spring law is a proposal; the chassis is held (no pitch, no load transfer dynamics),
the tyre forces are prescribed (no slip, no tyre compliance), the seat sits at the axle centre.
"""


def check_table(m, check):
    rows = []
    for _, r in check.iterrows():
        rows.append({"spring": r["axle"], "angle": r["angle_nrmse"],
                     **{f"{h} {s}": r[f"{h}_{s}_nrmse"] for s in ("longitudinal", "vertical") for h in ("front", "rear")},
                     **{f"{h} long. frictionless": r[f"{h}_longitudinal_nrmse_frictionless"] for h in ("front", "rear")},
                     "energy stack [J]": r["stack_energy"], "model / stack energy": r["energy_ratio"],
                     "stack secant / k_θL": r["stack_secant"] / m["windup_law"][r["axle"]]["k_L"],
                     "seat-force change stack, model [N]": f"{r['seat_force_change']:.0f}, {r['model_seat_force_change']:.0f}"})
    return pd.DataFrame(rows)


def verdict(m):
    return "\n".join(f"- {axle} spring: longitudinal hanger forces {100 * v['front_longitudinal_nrmse']:.1f} % (front "
                     f"hanger), {100 * v['rear_longitudinal_nrmse']:.1f} % (rear hanger) → "
                     f"{'met' if max(v['front_longitudinal_nrmse'], v['rear_longitudinal_nrmse']) <= 0.10 else 'missed'}"
                     for axle, v in m["stack_check"].items())


if __name__ == "__main__":
    raise SystemExit(main())
