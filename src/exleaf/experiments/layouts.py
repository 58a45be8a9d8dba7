"""Rung 2, layouts: EPLS identified at the normal layout, carried to the other layouts by each layout law.

Seed §4.1–4.2 (Eqs. 3.6–3.8, Table 3.4): k, k_L and k_UL identified from the outer loop at the
reference layout only are carried to every other hanger spacing by a layout law
(:mod:`exleaf.geometry.layout_law`: ``eq3.8``, ``effective-length`` with the spring's clamp length
(and its leaf graduation, for a graduated stack), ``clamped-stack`` with its stack
description, ``calibrated`` from the reference and one more layout) and predict the outer
loop there.  Every law is then combined with the continuous loaded length of the rig's curved
hangers (:class:`exleaf.laws.epls_variable.EPLSVariable`), and run at fixed length once more
with the hanger contacts' spacing at each record's mean deflection as its layout (the working
length, :meth:`exleaf.geometry.layout_law.ContinuousLength.working_layout`).

:func:`run` is study 02; :func:`stage` is the campaign stage ``layouts``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..analysis.metrics import all_metrics
from ..errors import ExleafError
from ..fit.identify import identify
from ..fit.layout_calibration import calibrate_layout_law
from ..geometry.hanger import HangerProfile, Hangers
from ..geometry.layout_law import ContinuousLength, LayoutLaw
from ..geometry.leaf_taper import taper_of_spring
from ..geometry.rig_layouts import load_layouts
from ..geometry.stack import load_spring
from ..laws import EPLS, make_law
from ..params import EPLSParams, Layout, params_from_dict, params_to_json
from ..paths import data_dir
from . import Result, load_record, record_path, stage_result
from .run_spec import decimate, physics_params, record_arrays

#: Laws compared, in the order of the tables.
LAWS = ("eq3.8", "effective-length", "clamped-stack", "calibrated")
#: Laws the campaign stage can apply from a spring's description alone.
STAGE_LAWS = LAWS[:3]
#: Formulation suffix of the continuous-length rows.
CONTINUOUS = "continuous length"
#: Formulation suffix of the effective-length rows without the leaf-graduation factor.
CLAMP_ONLY = "(clamp only)"
#: Formulation suffix of the effective-length rows with the leaf-graduation factor on a spring
#: whose leaves it does not describe (tapered, touching at the tips).
GRADUATION_FORCED = "(graduation forced)"
#: Formulation suffix of the fixed-length rows whose layouts are the hanger contacts' spacing at
#: each record's mean deflection (:meth:`exleaf.geometry.layout_law.ContinuousLength.working_layout`).
WORKING = "(working length)"


def key(formulation: str, law: str) -> str:
    """The metrics key ``"<formulation>, <law>"``."""
    return f"{formulation}, {law}"


#: The records :func:`run` reads from a user's ``data`` folder with the default :class:`Config`, as the
#: study's ``exleaf studies --data`` check reads them (:mod:`exleaf.studykit.needs`, without importing this).
#: The reference and the calibration layout of both springs; one more multi-leaf layout, as study
#: 02 judges the calibrated law on layouts it was not calibrated on (with none its verdicts
#: had nothing to judge, and a folder of normal-layout records crashed it: KeyError).
NEEDS = {
    "all": ["{multileaf,parabolic}_{normal,min}_outer"],
    "any": ["multileaf_pos1_outer", "multileaf_pos2_outer", "multileaf_pos3_outer", "multileaf_pos4_outer", "multileaf_pos5_outer"],
    "optional": ["parabolic_{pos1,pos2,pos3,pos4,pos5}_outer"],
}


@dataclass(frozen=True)
class Config:
    """The layouts case.

    Attributes
    ----------
    cases : tuple of (spring, tuple of EPLS formulations)
    layouts : tuple of str, optional
        Layout names of ``data/layouts.json`` (None: all of them).
    reference : str
        Layout of the identification record.
    calibration : tuple of str
        Layouts whose records calibrate the ``calibrated`` law (the reference and one more).
    signal : str
    hanger_radius : float or None
        Radius [m] of the rig's arc hangers, for the continuous-length and working-length rows
        (None: neither).
    working_length : bool
        Also carry the laws between the hanger contacts' spacings at each record's mean
        deflection (rows :data:`WORKING`) instead of the pins' spacings at zero load.
    source : str
        Who identified the parameters (the start of their ``source`` field).
    """

    cases: tuple = (("multileaf", ("elastic-linear", "elastic-nonlinear")), ("parabolic", ("elastic-linear",)))
    layouts: tuple | None = None
    reference: str = "normal"
    calibration: tuple = ("normal", "min")
    signal: str = "outer"
    hanger_radius: float | None = 0.04
    working_length: bool = True
    source: str = "exleaf study 02"


def spring_law(kind: str, spring: str) -> LayoutLaw:
    """The layout law ``kind`` for a spring of ``data/springs`` (its clamp length, its stack).

    ``effective-length`` takes the spring's clamp length with the rigid-clamp factor, and the
    leaf half lengths when the spring is a graduated stack (:func:`graduated_leaves`), or its
    leaves' drawing (:func:`exleaf.geometry.leaf_taper.taper_of_spring`) when they are tapered.
    ``calibrated`` needs records (:func:`exleaf.fit.layout_calibration.calibrate_layout_law`) and
    is not made here.
    """
    if kind == "eq3.8":
        return LayoutLaw()
    if kind not in STAGE_LAWS:
        raise ExleafError(f"layout law must be one of {', '.join(STAGE_LAWS)} here, got {kind!r}")
    if not (data_dir() / "springs" / f"{spring}.json").is_file():
        raise ExleafError(f"layout law {kind!r} needs a stack description of spring {spring!r} in data/springs")
    if kind == "clamped-stack":
        return LayoutLaw("clamped-stack", stack=spring)
    spec = load_spring(spring)
    drawing = taper_of_spring(spec)
    if drawing is not None:
        taper, half_lengths = drawing
        return LayoutLaw("effective-length", clamp_length=2.0 * spec.clamp.half_length, leaf_half_lengths=half_lengths, taper=taper)
    return LayoutLaw("effective-length", clamp_length=2.0 * spec.clamp.half_length, leaf_half_lengths=graduated_leaves(spec))


def master_leaf_shares(spring: str, layout_from: Layout, layout_to: Layout) -> dict:
    """How the master leaf and the others of a tapered spring follow the layout, by its
    drawing's effective-length law (:func:`spring_law`).

    Returns
    -------
    dict
        ``master``: ``k(layout_to)/k(layout_from)`` of the master leaf alone; ``others``: the same
        ratio of what the other leaves add to it; ``share``: their share [%] of the rate at
        ``layout_from``.
    """
    law = spring_law("effective-length", spring)
    if law.taper is None:
        raise ExleafError(f"spring {spring!r} has no tapered leaves")
    one = replace(law, leaf_half_lengths=law.leaf_half_lengths[:1])
    (m0, t0), (m1, t1) = ((float(one.stiffness(lay.a, lay.b)), float(law.stiffness(lay.a, lay.b))) for lay in (layout_from, layout_to))
    return {"master": m1 / m0, "others": (t1 - m1) / (t0 - m0), "share": 100.0 * (1.0 - m0 / t0)}


def graduated_leaves(spec) -> tuple:
    """Leaf half lengths [m] of a graduated stack, master first, for the leaf-graduation factor.

    Only a stack of leaves of one constant thickness that touch along their length is one (the
    factor's assumptions); for any other (tapered leaves, tip contact) the result is ``()``.
    """
    leaves = tuple(spec.leaves)
    uniform = all(not isinstance(lf.thickness, tuple) and lf.thickness == leaves[0].thickness for lf in leaves)
    if not uniform or any(lf.contact != "full" for lf in leaves[1:]):
        return ()
    return tuple(lf.half_length for lf in leaves)


def rig_hangers(spring: str, layout: Layout, radius: float) -> ContinuousLength:
    """``spring`` (``data/springs``, the beam as built) on the rig's arc hangers at ``layout``."""
    arc = HangerProfile("arc", radius)
    hangers = Hangers(layout, arc, arc, source=f"the leaf-stack rig's arc hangers, R = {radius * 1e3:g} mm")
    return ContinuousLength(hangers, {"stack": spring})


def run(config: Config = Config(), data=None) -> Result:
    """Identify at the reference layout, carry to every layout with a record by every law, predict.

    Laws that need the spring's description (effective length, clamped stack) and the
    continuous-length rows join on springs that have one in ``data/springs``; the calibrated
    law needs records at the ``config.calibration`` layouts.

    Returns
    -------
    Result
        ``metrics[spring]["<formulation>, <law>"][layout]``: :func:`exleaf.analysis.metrics.all_metrics`;
        the continuous-length rows are ``"<formulation> + continuous length, <law>"`` for every
        law; the effective-length law also without its leaf-graduation factor on a graduated
        spring, ``"<formulation> (clamp only), effective-length"``, and with it on any other,
        ``"<formulation> (graduation forced), effective-length"``; with ``config.working_length``
        every law also between the working layouts, ``"<formulation> (working length), <law>"``
        (the reference record identified at its working layout, the calibrated law calibrated
        on the working layouts); ``texts``: the parameter
        file of the continuous-length law with the smallest worst NRMSE per spring and
        formulation; ``curves[(spring, layout)]``: ``record``
        (DataFrame), ``layout`` (Layout) and ``predicted`` {key: force [N]};
        ``tables["stiffness"]``: k, k_L, k_UL identified at each layout from its own record and
        k_L by every law from the reference; ``tables["laws"]``: the laws used, per spring;
        ``tables["working"]``: each record's mean deflection and its layout at zero load and at
        that deflection.
    """
    all_layouts = load_layouts()
    names = config.layouts or tuple(all_layouts)
    result = Result()
    stiff_rows, law_rows, working_rows = [], [], []
    for spring, models in config.cases:
        available = {n: all_layouts[n] for n in names if record_path(f"{spring}_{n}_{config.signal}", data).is_file()}
        if config.reference not in available:
            continue
        records = {n: load_record(f"{spring}_{n}_{config.signal}", data) for n in available}
        ref = records[config.reference]
        described = (data_dir() / "springs" / f"{spring}.json").is_file()
        m_spring = result.metrics[spring] = {}
        for n, layout in available.items():
            result.curves[(spring, n)] = {"record": records[n], "layout": layout, "predicted": {}}
        for model in models:
            base, _ = identify(
                ref["time"],
                ref["displacement"],
                ref["force"],
                model,
                layout=available[config.reference],
                source=f"{config.source}: {spring} {config.reference} layout",
            )
            laws = _laws(spring, described, base, records, available, config.calibration)
            variants = [("", kind, law) for kind, law in laws.items()] + [
                (f" {suffix}", "effective-length", law) for suffix, law in _leaf_checks(laws, spring)
            ]
            for suffix, kind, law in variants:
                formulation = model + suffix
                carried = _predict(result, spring, key(formulation, kind), base, law, available, records)
                if model == models[0]:
                    column = kind + suffix
                    law_rows.append({"spring": spring, "law": column, "label": law.label, "ineffective_length": law.inactive})
                    for name, p in carried.items():
                        row = _stiffness_row(stiff_rows, spring, name, available[name], records[name])
                        row[f"k_L_{column}"] = p.k_L
            if described and config.hanger_radius and config.working_length:
                deflection = {n: float(np.mean(records[n]["displacement"])) for n in available}
                working = {n: rig_hangers(spring, lay, config.hanger_radius).working_layout(deflection[n]) for n, lay in available.items()}
                if model == models[0]:
                    working_rows += [
                        {
                            "spring": spring,
                            "layout": n,
                            "deflection": deflection[n],
                            "a": lay.a,
                            "b": lay.b,
                            "a_working": working[n].a,
                            "b_working": working[n].b,
                        }
                        for n, lay in available.items()
                    ]
                base_w = replace(base, layout=working[config.reference])
                for kind, law in _laws(spring, described, base_w, records, working, config.calibration).items():
                    _predict(result, spring, key(f"{model} {WORKING}", kind), base_w, law, working, records)
            if described and config.hanger_radius:
                files = {
                    key(f"{model}{suffix} + {CONTINUOUS}", kind): _continuous(
                        result, spring, model + suffix, model, law, kind, records, available, config
                    )
                    for suffix, kind, law in variants
                }
                best = min(files, key=lambda name: max(v["nrmse"] for v in m_spring[name].values()))
                result.texts[f"params_{spring}_{model}_continuous.json"] = files[best]
    result.tables["stiffness"] = pd.DataFrame(stiff_rows)
    result.tables["laws"] = pd.DataFrame(law_rows)
    result.tables["working"] = pd.DataFrame(working_rows)
    return result


def _laws(spring, described, base, records, layouts, calibration) -> dict:
    """``{kind: LayoutLaw}`` of :data:`LAWS` for ``spring``: those of its description (only
    Eq. 3.8 without one) and the law calibrated on the records at the ``calibration`` layouts
    (``layouts``: the layout of each record) when there are two of them."""
    laws = {kind: spring_law(kind, spring) for kind in STAGE_LAWS if described or kind == "eq3.8"}
    calibration = [n for n in calibration if n in layouts]
    if len(set(calibration)) >= 2:
        effective = laws.get("effective-length")
        laws["calibrated"] = calibrate_layout_law(
            [records[n] for n in calibration],
            [layouts[n] for n in calibration],
            base,
            effective.clamp_length if effective else None,
            effective.leaf_half_lengths if effective and effective.taper is None else (),
        )
    return laws


def _predict(result, spring, name, base, law, layouts, records) -> dict:
    """``base`` carried by ``law`` to every record's layout and run on its displacement: the rows
    ``metrics[spring][name]`` and the curves; returns the carried parameters by layout name."""
    carried = {n: base.with_stiffness_ratio(law.scale(base.layout, lay), lay, law.label) for n, lay in layouts.items()}
    m_law = result.metrics[spring][name] = {}
    for n, p in carried.items():
        x, F = records[n]["displacement"].to_numpy(), records[n]["force"].to_numpy()
        pred = EPLS(p).simulate(x)
        m_law[n] = all_metrics(F, pred, x)
        result.curves[(spring, n)]["predicted"][name] = pred
    return carried


def _leaf_checks(laws, spring):
    """The effective-length law without what it knows of the leaves: without the leaf-graduation
    factor or the taper (:data:`CLAMP_ONLY`, the clamp alone), and on a tapered spring with the
    graduation factor of its leaf lengths in place of the taper (:data:`GRADUATION_FORCED`), to
    show what each does where it applies and where not."""
    effective = laws.get("effective-length")
    if effective is None:
        return []
    clamp_only = [(CLAMP_ONLY, replace(effective, leaf_half_lengths=(), taper=None))]
    if effective.taper is not None:
        return clamp_only + [(GRADUATION_FORCED, replace(effective, taper=None))]
    if effective.leaf_half_lengths:
        return clamp_only
    leaves = tuple(lf.half_length for lf in load_spring(spring).leaves)
    return [(GRADUATION_FORCED, replace(effective, leaf_half_lengths=leaves))]


def _stiffness_row(rows, spring, name, layout, record):
    """The stiffness-table row of ``(spring, name)``, made with the identified stiffnesses."""
    for row in rows:
        if row["spring"] == spring and row["layout"] == name:
            return row
    own, _ = identify(record["time"], record["displacement"].to_numpy(), record["force"].to_numpy(), "elastic-linear", layout=layout)
    row = {
        "spring": spring,
        "layout": name,
        "a": layout.a,
        "b": layout.b,
        "loaded_length": layout.loaded_length,
        "k_L_measured": own.k_L,
        "k_UL_measured": own.k_UL,
        "k_measured": own.k,
    }
    rows.append(row)
    return row


def _continuous(result, spring, formulation, model, law, kind, records, available, config) -> str:
    """The law ``kind`` with the continuous loaded length of the rig's arc hangers (rows of
    ``formulation``, the EPLS ``model`` with a qualifier).

    The reference record is identified in the variable ``ξ = s(x)·x`` of the reference layout's
    geometry (EPLS in ``ξ`` is :class:`EPLSVariable`), so that the parameters are those of the
    spring at its free spans, without the stiffening the curved hangers add over the stroke.
    Returns the parameters, with their layout law and hangers, as a parameter file (``make_law``
    of it is the law of these rows).
    """
    ref_layout = available[config.reference]
    ref = records[config.reference]
    hangers = rig_hangers(spring, ref_layout, config.hanger_radius)
    probe = EPLSParams("elastic-linear", k=3.0, k_L=2.0, k_UL=1.0, layout=ref_layout, layout_law=law, continuous_length=hangers)
    xi = make_law(probe).xi(ref["displacement"].to_numpy())
    base, _ = identify(
        ref["time"],
        xi,
        ref["force"],
        model,
        layout=ref_layout,
        source=f"{config.source}: {spring} {config.reference} layout, continuous length on R = {config.hanger_radius * 1e3:g} mm hangers",
    )
    base = replace(base, layout_law=law, continuous_length=hangers)
    name = key(f"{formulation} + {CONTINUOUS}", kind)
    m = result.metrics[spring][name] = {}
    for n, lay in available.items():
        x, F = records[n]["displacement"].to_numpy(), records[n]["force"].to_numpy()
        carried = make_law(base.with_layout(lay))
        pred = carried.simulate(x)
        m[n] = dict(
            all_metrics(F, pred, x),
            loaded_length_change=float(np.ptp(carried.params.continuous_length.geometry.loaded_length(x)) / lay.loaded_length),
        )
        result.curves[(spring, n)]["predicted"][name] = pred
    return params_to_json(base)


def stage(spec: dict) -> dict:
    """Campaign stage ``layouts``: the run's parameters (identified at their own layout, with the
    run's ``parameters`` and ``factors``) carried to the run's layout by ``options.layout_law``
    (:data:`STAGE_LAWS`, from the spring's description), then the force law alone on the run's
    record.  Needs an EPLS model."""
    base = params_from_dict(spec["inputs"]["params"])
    if not isinstance(base, EPLSParams):
        raise ExleafError(f"the layouts stage needs an EPLS model, not {base.model!r}")
    at_base = physics_params(dict(spec, layout={"a": base.layout.a, "b": base.layout.b}))
    law = spring_law(spec["options"]["layout_law"], spec["spring"])
    layout = Layout(spec["layout"]["a"], spec["layout"]["b"])
    carried = at_base.with_stiffness_ratio(law.scale(at_base.layout, layout), layout, law.label)
    t, x, F = record_arrays(spec)
    t0 = time.perf_counter()
    pred = EPLS(carried).simulate(x)
    cost = time.perf_counter() - t0
    return stage_result(
        all_metrics(F, pred, x),
        cost,
        {"k": carried.k, "k_L": carried.k_L, "k_UL": carried.k_UL, "n_samples": int(x.size)},
        decimate(spec.get("trace_points", 0), time=t, displacement=x, force=F, predicted=pred),
    )
