"""Eye-and-shackle springs: EPLS with the shackle's loaded length against the leaf-stack rig.

The leaf-stack rig hangs the spring from an eye and a swinging shackle
(:mod:`exleaf.exudyn.leafstack`, ``ends=``); its eye positions are those of the settled,
unloaded spring (:func:`rig_geometry`), the shackle is given.  EPLS is identified on the rig's
outer loop and predicts its random record, in two length models:

``fixed``
    plain EPLS identified on the displacement (the loaded length of the unloaded spring);
``continuous``
    EPLS in ``ξ = s(x)·x`` (:class:`exleaf.laws.epls_variable.EPLSVariable`) with the spans of
    :class:`exleaf.geometry.shackle.EyeShackleGeometry` and Eq. 3.8, identified on ``ξ`` of the
    outer loop (the same law: EPLS applied to ``ξ``).

The pin forces are predicted from the predicted seat force by the geometry's statics
(:meth:`~exleaf.geometry.shackle.EyeShackleGeometry.pin_forces`, a seat free to slide and turn,
as the rig's) and compared with the rig's pin forces.  Metrics: NRMSE (RMS error over the
reference's range, :func:`exleaf.analysis.metrics.nrmse`) of the seat force and of the four pin
force components.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.metrics import nrmse
from ..errors import ExleafError
from ..fit.identify import identify
from ..geometry.layout import Layout
from ..geometry.shackle import EyeShackleGeometry, Shackle
from ..laws import EPLS
from ..laws.epls_variable import EPLSVariable

#: Rig columns of the pin forces: (geometry key, rig column) for a shackle at the rear end.
PIN_KEYS = ("eye_x", "eye_z", "shackle_x", "shackle_z")
LENGTH_MODELS = ("fixed", "continuous")
#: Shackle kinds whose rig records are solved sample by sample (see :func:`record`).
SAMPLE_STEPPED = ("tension",)


def rig_geometry(spring, shackle: Shackle, source: str = "") -> EyeShackleGeometry:
    """The eye-and-shackle geometry of the leaf-stack rig: the settled, unloaded spring's main
    leaf end nodes as the eye centres, and ``shackle``.

    Parameters
    ----------
    spring : str, Path or SpringStack
        The spring (:func:`exleaf.geometry.stack.load_spring`).
    shackle : Shackle
    source : str
        Text for the geometry's ``source``.
    """
    from ..exudyn.leafstack import build_rig
    from ..exudyn.leafstack_run import settle, unloaded_ends
    from ..geometry.stack import SpringStack, load_spring

    spec = spring if isinstance(spring, SpringStack) else load_spring(spring)
    rig = build_rig(spec, Layout(1.0, 1.0), ends=shackle)
    settle(rig)
    ends = unloaded_ends(rig)
    return EyeShackleGeometry(
        Layout(ends["front"][0], -ends["rear"][0]),
        (-ends["front"][1], -ends["rear"][1]),
        shackle,
        source or "the leaf-stack rig's settled, unloaded spring",
        "rig",
    )


def pin_columns(shackle: Shackle) -> dict:
    """Geometry key -> rig column of the pin forces (the rig's ``*_force_y`` is vertical)."""
    eye = "front" if shackle.end == "rear" else "rear"
    return {"eye_x": f"{eye}_force_x", "eye_z": f"{eye}_force_y", "shackle_x": f"{shackle.end}_force_x", "shackle_z": f"{shackle.end}_force_y"}


@dataclass(frozen=True)
class ShackleComparison:
    """Predictions and metrics of one identification / prediction pair (see :func:`compare`)."""

    params: dict
    metrics: dict  # {length model: {"force": nrmse, "eye_x": ..., ...}}, on the predicted record
    fit_metrics: dict  # the same on the identification record
    predicted: dict  # {length model: {"force": array, "eye_x": array, ...}} on the predicted record


def _predict(law, geometry: EyeShackleGeometry, x) -> dict:
    F = law.simulate(x)
    out = {"force": F}
    out.update({k: v for k, v in geometry.pin_forces(x, F).items() if k in PIN_KEYS})
    return out


def _scores(pred: dict, record, cols: dict) -> dict:
    m = {"force": nrmse(record["force"].to_numpy(), pred["force"])}
    for k in PIN_KEYS:
        m[k] = nrmse(record[cols[k]].to_numpy(), pred[k])
    return m


def compare(identification, prediction, geometry: EyeShackleGeometry, model: str = "elastic-nonlinear", envelope: str = "line") -> ShackleComparison:
    """Identify EPLS on one rig record and predict another, fixed and continuous loaded length.

    Parameters
    ----------
    identification, prediction : pandas.DataFrame
        Rig records of the eye-and-shackle rig (:func:`exleaf.exudyn.leafstack_run.run_rig`
        with ``ends``): ``time``, ``displacement`` [m], ``force`` [N] and the pin forces.
    geometry : EyeShackleGeometry
        The rig's geometry (:func:`rig_geometry`).
    model : {"elastic-linear", "elastic-nonlinear"}
    envelope : {"line", "curve"}
        EPLS envelopes (:func:`exleaf.fit.identify.identify`).

    Returns
    -------
    ShackleComparison
    """
    if not isinstance(geometry, EyeShackleGeometry):
        raise ExleafError("compare needs an EyeShackleGeometry")
    cols = pin_columns(geometry.shackle)
    for df, what in ((identification, "identification"), (prediction, "prediction")):
        missing = [c for c in ("time", "displacement", "force", *cols.values()) if c not in df]
        if missing:
            raise ExleafError(f"{what} record lacks column(s) {', '.join(missing)}")
    t0, x0, F0 = (identification[c].to_numpy() for c in ("time", "displacement", "force"))
    x1 = prediction["displacement"].to_numpy()
    params, metrics, fit_metrics, predicted = {}, {}, {}, {}
    probe = EPLSVariable(identify(t0, x0, F0, model, layout=geometry.layout, envelope="line")[0], geometry)
    for name in LENGTH_MODELS:
        if name == "fixed":
            p, _ = identify(t0, x0, F0, model, layout=geometry.layout, envelope=envelope)
            law = EPLS(p)
        else:
            p, _ = identify(t0, probe.xi(x0), F0, model, layout=geometry.layout, envelope=envelope)
            law = EPLSVariable(p, geometry)
        params[name] = p
        fit_metrics[name] = _scores(_predict(law, geometry, x0), identification, cols)
        predicted[name] = _predict(law, geometry, x1)
        metrics[name] = _scores(predicted[name], prediction, cols)
    return ShackleComparison(params, metrics, fit_metrics, predicted)


@dataclass(frozen=True)
class Config:
    """The eye-and-shackle case.

    Attributes
    ----------
    spring : str
        A spring of ``data/springs``.
    shackles : tuple of Shackle
        Shackles to run (each its own rig records).
    identify_on, predict : str
        Rig signals (:func:`exleaf.analysis.signals.named_signal`) to identify on and to predict.
    models : tuple of str
        EPLS formulations.
    target : float
        NRMSE bound on the predicted seat force and pin forces.
    run_rig : bool
        Run the rig for a record missing from the folder; ``False``: a missing prediction record
        leaves that shackle with its identification metrics only.
    """

    spring: str = "multileaf"
    shackles: tuple = (Shackle("rear", 0.1, 0.17453292519943295, "compression"), Shackle("rear", 0.1, 0.17453292519943295, "tension"))
    identify_on: str = "outer"
    predict: str = "random"
    models: tuple = ("elastic-nonlinear", "elastic-linear")
    target: float = 0.05
    run_rig: bool = True


def record(spring: str, shackle: Shackle, signal: str, folder=None, run_missing: bool = True):
    """The rig record of ``spring`` on ``shackle`` for ``signal``: read from
    ``folder/rig_<spring>_<kind>_<signal>.csv`` when there, else run (about a minute per
    record on a free core) and written there; ``None`` when missing and not ``run_missing``.

    A tension shackle's rig is solved sample by sample (``sample_steps`` of
    :func:`exleaf.exudyn.leafstack_run.run_rig`): its wind-up mode (the chassis turning about
    the seat) goes soft on loading near −38 mm, where a solve over the whole signal lets
    Newton's method jump to the shackle over centre."""
    import pandas as pd

    from ..exudyn.leafstack_run import run_named

    path = None
    if folder is not None:
        from pathlib import Path

        path = Path(folder) / f"rig_{spring}_{shackle.kind}_{signal}.csv"
        if path.is_file():
            return pd.read_csv(path)
    if not run_missing:
        return None
    df = run_named(spring, "normal", signal, ends=shackle, sample_steps=shackle.kind in SAMPLE_STEPPED)
    if path is not None:
        df.to_csv(path, index=False)
    return df


def run(config: Config = Config(), folder=None, curves: dict | None = None) -> dict:
    """Metrics ``{kind: {model: {"identified": {length model: {...}}, "predicted": {...}}}}`` and
    the geometry's own check against the rig (``"statics"``: pin forces from the rig's seat
    force; ``"kinematics"``: largest shackle-angle [deg] and loaded-length [mm] errors).

    Without a prediction record (``config.run_rig`` off) a shackle's ``predicted`` is ``None``.
    ``curves``, a dict, receives per shackle key the records and the first model's predictions
    (``{"record": frame, "columns", "predicted": {length model: {...}}, "signal"}``, on the
    prediction record where there is one, else on the identification record)."""
    out = {}
    for sh in config.shackles:
        g = rig_geometry(config.spring, sh)
        ident = record(config.spring, sh, config.identify_on, folder)
        pred = record(config.spring, sh, config.predict, folder, run_missing=config.run_rig)
        x = ident["displacement"].to_numpy()
        st = g.state(x)
        pf = g.pin_forces(x, ident["force"].to_numpy())
        cols = pin_columns(sh)
        case = {
            "kinematics": {
                "angle_error_deg": float(np.degrees(np.max(np.abs(st.angle - ident["shackle_angle"])))),
                "loaded_length_error_mm": float(1e3 * np.max(np.abs(st.loaded_length - ident["loaded_length"]))),
                "loaded_length_change_mm": float(1e3 * np.ptp(ident["loaded_length"])),
            },
            "statics": {k: nrmse(ident[c].to_numpy(), pf[k]) for k, c in cols.items()},
        }
        for model in config.models:
            cmp = compare(ident, ident if pred is None else pred, g, model=model)
            metrics = None if pred is None else cmp.metrics
            case[model] = {"identified": cmp.fit_metrics, "predicted": metrics, "params": {k: p.to_dict() for k, p in cmp.params.items()}}
            if curves is not None and model == config.models[0]:
                curves[f"{sh.end}_{sh.kind}"] = {
                    "record": ident if pred is None else pred,
                    "predicted": cmp.predicted,
                    "columns": {"force": "force", **cols},
                    "signal": config.identify_on if pred is None else config.predict,
                }
        out[f"{sh.end}_{sh.kind}"] = case
    return out


if __name__ == "__main__":  # python -m exleaf.experiments.shackle [FOLDER]
    import json
    import sys

    folder = sys.argv[1] if len(sys.argv) > 1 else None
    print(json.dumps(run(folder=folder), indent=1, default=float))
