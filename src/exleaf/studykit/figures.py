"""Figures more than one study draws (the five-seed spread of the networks, studies 04 and 05) and
those of a study's added section (the eye-and-shackle pin forces, study 03)."""

from __future__ import annotations

import textwrap

import numpy as np
from matplotlib.ticker import FuncFormatter

from .pages import plt

#: Marks of the reference models of a case (EPLS...), in the order they are met.
_REFERENCE_MARKS = ("x", "+", "1", "*")


def seed_spread_figure(out, spread: dict, title: str, filename: str = "seed_spread.png"):
    """NRMSE per training seed of every case, the target as a line, the references as black marks.

    Parameters
    ----------
    out : exleaf.studykit.pages.StudyOutput
    spread : dict
        :func:`exleaf.experiments.seeds.spread_metrics`: ``target_nrmse`` and ``cases``
        (label -> ``records``, ``network``, ``nrmse_by_seed``, ``references``).
    title : str
    filename : str

    Returns
    -------
    pathlib.Path
        The PNG written.  The NRMSE axis is logarithmic when the values span more than a
        factor 20; the legend sits right of the axes.
    """
    cases = spread["cases"]
    seeds = list(next(iter(cases.values()))["nrmse_by_seed"])
    fig, ax = plt.subplots(figsize=(2.0 + 1.6 * len(cases), 4.8))
    offsets = np.linspace(-0.32, 0.12, len(seeds))  # the references at +0.25
    values = [100 * spread["target_nrmse"]]
    for j, seed in enumerate(seeds):
        y = [100 * c["nrmse_by_seed"][seed] for c in cases.values()]
        values += y
        ax.plot(np.arange(len(cases)) + offsets[j], y, "o", color=f"C{j}", ms=7, label=f"seed {seed}")
    marks = {}
    for i, c in enumerate(cases.values()):
        for label, e in c["references"].items():
            first = label not in marks
            mark = marks.setdefault(label, _REFERENCE_MARKS[len(marks) % len(_REFERENCE_MARKS)])
            ax.plot([i + 0.25], [100 * e], mark, color="k", ms=10, mew=1.6, label=label if first else None)
            values.append(100 * e)
    ax.axhline(100 * spread["target_nrmse"], color="C3", ls="--", lw=1.2, label=f"target: {100 * spread['target_nrmse']:g} % for every seed")
    if max(values) / min(values) > 20:
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "25" else ""))
    ax.set_xticks(
        np.arange(len(cases)),
        [
            "\n".join([textwrap.fill(c["records"], 28), textwrap.fill(c["network"], 28), "trained on " + " + ".join(c["trained_on"])])
            for c in cases.values()
        ],
        fontsize=8,
    )
    ax.set_xlim(-0.6, len(cases) - 0.4)
    ax.set(ylabel="NRMSE on the unseen record [%]", title=title)
    ax.grid(alpha=0.3, which="both", axis="y")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return out.save_figure(fig, filename)


def pin_force_figure(out, curves: dict, filename: str = "shackle_pin_forces.png", window: float = 30.0):
    """Seat and pin forces over time, leaf-stack rig against EPLS with a fixed and a continuous
    loaded length, one row per shackle record.

    Parameters
    ----------
    out : exleaf.studykit.pages.StudyOutput
    curves : dict
        :func:`exleaf.experiments.shackle.run`'s ``curves``: per shackle ``record`` (the rig's
        frame), ``columns`` (its column of each force), ``predicted`` (length model ->
        ``force``, ``eye_x``, ... [N]) and ``signal``.
    filename : str
    window : float
        Time shown [s], from the record's start.
    """
    from ..experiments.shackle import PIN_KEYS

    panels = (("force", "seat force"),) + tuple((k, "{} pin force, {}".format(*k.split("_"))) for k in PIN_KEYS)
    fig, axes = plt.subplots(len(curves), len(panels), figsize=(3.8 * len(panels), 3.2 * len(curves)), squeeze=False)
    for row, (key, c) in zip(axes, curves.items()):
        kind, cols = key.split("_")[-1], c["columns"]
        t = c["record"]["time"].to_numpy()
        for ax, (k, label) in zip(row, panels):
            ax.plot(t, c["record"][cols[k]] / 1e3, "k", lw=1.2, label="leaf-stack rig")
            for (length, pred), style in zip(c["predicted"].items(), ("C0--", "C3-")):
                ax.plot(t, pred[k] / 1e3, style, lw=0.9, label=f"EPLS, {length} length")
            ax.set(xlabel="time [s]", ylabel=f"{label} [kN]", title=f"{kind} shackle, {c['signal']}", xlim=(t[0], min(t[-1], t[0] + window)))
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    return out.save_figure(fig, filename)
