"""Uncertainty rung checked against the leaf stack: one corner of the truck, bands and the truth.

The truck's bands (:mod:`exleaf.experiments.uncertainty`) cannot be checked against the spring
whose rig records the laws were fitted to: the truck is a 3D model and the leaf stack a planar
beam model.  What exists is one corner of the truck with the leaf stack in it: the simplified
suspension with the chassis free in heave (:func:`exleaf.exudyn.suspension.simulate_suspension`)
and its high-fidelity counterpart, the leaf stack under the same free chassis
(:func:`exleaf.exudyn.leafstack_free.leafstack_suspension_free`).  The corner here is

* the truck's rear spring (``data/vehicle/truck_4x2.json``: the multileaf spring of
  ``data/springs/multileaf.json`` on its R = 40 mm arc hangers at the normal layout);
* the rear corner's sprung mass, half the rear axle's lever-rule share of the chassis
  (:meth:`~exleaf.descriptions.vehicle.VehicleSpec.axle_load`), heave only;
* the axle moved by the rear left wheel's road profile, enveloped over the rear tyre's contact
  length (:func:`~exleaf.descriptions.vehicle.wheel_profiles`), over a window of the drive
  (from its start by default; a later ``start`` gives a held-out window).  Neither
  model has a tyre or a damper: the leaf stack's seat is driven by an actuator, so the axle
  follows the enveloped road as if the tyre were rigid, and the spring's friction is the only
  damping.  The corner is harsher than the truck (no tyre filters the road, no damper) and a
  harder test of the laws (nothing but the spring shapes the response);
* the leaves' own mass in both: the leaf stack has it in its beams; the connector corner
  carries its consistent mass on the seat and chassis coordinates from the seat-loaded beam's
  shape (:func:`corner_leaf_mass`, :mod:`exleaf.geometry.leaf_mass`), driven by the seat
  acceleration the leaf stack's solver applies to the same path
  (:func:`stack_seat_acceleration`: generalized-alpha at one step per sample realises more than
  the path's second difference towards the Nyquist frequency, and the leaf stack's leaves see
  that), so that both models' seat and hanger forces carry the same inertia.

The *reference* is the leaf stack in that corner; the *band* is the same corner with connector
laws: ``draws`` EPLS parameter sets (fixed loaded length) drawn from the covariance of the fit on
the leaf stack's rig record (the multileaf outer loop; the same draws as the truck's rear
spring: :func:`exleaf.experiments.uncertainty.draw_seed`), and each law of
:data:`~exleaf.experiments.uncertainty.LAWS` whose fit NRMSE on the spring's records is at most
``max_nrmse``.  Metrics per road (:data:`METRICS`): the sprung mass's ISO 2631-1 Wk-weighted
acceleration a_w [m/s²], the damage-equivalent load range (Wöhler exponent 5, one cycle per
second) of the seat force and of each hanger's vertical force [N], and the largest seat force
[N] (the seat's bending moment, hence the main leaf's peak stress, scales with it).
:func:`summary` gives the bands (:func:`exleaf.analysis.spread.spread_table`, the total band of
both sources) and the share of roads × metrics with the leaf stack inside.

:func:`stage` is one campaign run (a draw, a law or the leaf stack on one road);
:func:`run` runs a whole :class:`Config` in this process.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..analysis import ride
from ..analysis import spread as spread_
from ..descriptions.suspension import GRAVITY, RigidPart, SuspensionSpec, connector_law
from ..descriptions.vehicle import wheel_profiles
from ..errors import ExleafError
from ..fit.covariance import check_covariance, draw_epls
from ..paths import data_dir
from . import Result
from .uncertainty import DRAWN_LAW, LAWS, ROADS, _fancher, _vehicle, draw_seed, law_nrmse, spring_covariance, timed_run

#: The truck's axle whose corner is modelled, and the leaf-stack file of its spring.
AXLE = "rear"
STACK = "springs/multileaf.json"
#: The reference's name in the runs table (a law of its own, outside the band).
LEAFSTACK = "leafstack"
#: Sampling of the road and of the outputs [Hz]: the Wk weighting reaches 80 Hz, the leaf
#: stack's solver step is 5 ms.
SAMPLE_RATE = 200.0
#: Solver steps of the simplified suspension per sample.
STEPS_PER_SAMPLE = 2
#: Wöhler exponent of the damage-equivalent loads.
WOHLER = 5.0
#: Metrics of a run, in the order of the tables and the figure.
METRICS = ("a_w", "del_seat_force", "del_front_vertical", "del_rear_vertical", "peak_seat_force")
SOURCES = ("parameters", "law", LEAFSTACK)
#: Length of each drive of :data:`~exleaf.experiments.uncertainty.ROADS` [s].
DRIVE = 20.0


@dataclass(frozen=True)
class Config:
    """A whole corner case.

    Attributes
    ----------
    draws : int
        Parameter sets drawn.
    laws : tuple of str
        Laws of :data:`~exleaf.experiments.uncertainty.LAWS` run at their nominal parameters.
    roads : tuple of str
        Drives of :data:`~exleaf.experiments.uncertainty.ROADS`.
    duration : float
        Seconds of each road driven [s] (``start + duration`` at most 20).
    start : float
        Start of the window within each 20 s drive [s] (0: from the road's start).
    seed : int
        Seed of the draws.
    max_nrmse : float
        Largest fit NRMSE on the spring's records for a law to enter the band.
    covariance : str
        Source of the draws' covariance (:func:`exleaf.experiments.uncertainty.spring_covariance`).
    """

    draws: int = 16
    laws: tuple = LAWS
    roads: tuple = ROADS
    duration: float = 3.0
    seed: int = 2027
    max_nrmse: float = 0.05
    covariance: str = "fit"
    start: float = 0.0

    def __post_init__(self):
        bad = [x for x in self.laws if x not in LAWS] + [r for r in self.roads if r not in ROADS]
        if bad:
            raise ExleafError(f"unknown law(s) or road(s) {bad}; laws: {', '.join(LAWS)}; roads: {', '.join(ROADS)}")
        check_covariance(self.covariance)
        _check_window(self.start, self.duration)


def _check_duration(duration) -> float:
    if not (isinstance(duration, (int, float)) and 0 < float(duration) <= 20.0):
        raise ExleafError(f"duration must lie in (0, 20] s, got {duration!r}")
    return float(duration)


def _check_window(start, duration) -> tuple[float, float]:
    """``(start, duration)`` [s] of a window within a drive's 20 s, or a one-line error."""
    duration = _check_duration(duration)
    if not (isinstance(start, (int, float)) and not isinstance(start, bool) and 0 <= float(start) and float(start) + duration <= DRIVE):
        raise ExleafError(f"start must lie in [0, {DRIVE:g} - duration] s, got start {start!r} with duration {duration:g} s")
    return float(start), duration


@functools.lru_cache(maxsize=None)
def corner_spec() -> SuspensionSpec:
    """The corner as a simplified suspension: the truck's rear spring mount and axle, the rear
    corner's sprung mass (its inertia plays no part: the chassis only heaves)."""
    v = _vehicle()
    ax = v.axles[AXLE]
    mass = 0.5 * v.axle_load(AXLE) / GRAVITY
    scale = mass / v.chassis.mass
    chassis = RigidPart(mass, tuple(scale * i for i in v.chassis.inertia))
    source = f"the {AXLE} corner of {v.name}: its spring mount and axle, half the axle's share of the chassis ({mass:.0f} kg)"
    return SuspensionSpec(f"{v.name}_{AXLE}_corner", source, ax.spring, ax.body, chassis)


def excitation(road: str, duration: float, start: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``(t, x)``: sample times [s] at :data:`SAMPLE_RATE` from 0 and the axle displacement [m]
    in the spring's convention (negative: into the spring), the road's rise under the rear left
    wheel (enveloped profile) from the window's first sample, the window ``duration`` [s] long
    from ``start`` [s] into the drive."""
    from .vehicle import roads

    if road not in ROADS:
        raise ExleafError(f"unknown road {road!r}; known: {', '.join(ROADS)}")
    d = roads()[road]
    profile = wheel_profiles(_vehicle(), d)[AXLE][0]
    start, duration = _check_window(start, duration)
    t = np.arange(int(round(duration * SAMPLE_RATE)) + 1) / SAMPLE_RATE
    h = profile.height(d.speed * (start + t))
    return t, -(h - h[0])


def corner_metrics(frame: pd.DataFrame) -> dict:
    """:data:`METRICS` of a corner's frame (the suspension's columns, evenly sampled; SI)."""
    t = frame["time"].to_numpy()
    duration = float(t[-1] - t[0])
    fs = (t.size - 1) / duration
    out = {"a_w": ride.weighted_rms(frame["chassis_acceleration"].to_numpy(), fs, "k")}
    for col in ("seat_force", "front_vertical", "rear_vertical"):
        out[f"del_{col}"] = ride.damage_equivalent_load(frame[col].to_numpy(), m=WOHLER, duration=duration)
    out["peak_seat_force"] = float(np.max(np.abs(frame["seat_force"].to_numpy())))
    out["static_deflection"] = float(frame["seat_deflection"].iloc[0])
    return out


def drawn_law(draw: int, seed: int, covariance: str = "fit") -> tuple[object, dict]:
    """``(law, row)``: the ``draw``-th EPLS parameter set of the corner's spring from its
    ``covariance`` (the truck's rear spring's draw) and its record NRMSE."""
    cov = spring_covariance(AXLE, covariance)
    (p,) = draw_epls(cov, 1, draw_seed(seed, AXLE, draw), source=f"draw {draw} of seed {seed}")
    row = {"nrmse": float(cov.record_nrmse(cov.coordinates.theta(cov.coordinates.values_of(p))))}
    row.update({f"{AXLE}_{n}": float(getattr(p, n)) for n in ("k", "k_L", "k_UL", "yield_fraction") if getattr(p, n, None) is not None})
    return connector_law(corner_spec().spring, DRAWN_LAW, p), row


def nominal_law(law: str) -> tuple[object, dict]:
    """``(law, row)``: a law's nominal parameters on the corner's spring and its fit NRMSE."""
    mount = corner_spec().spring
    f = connector_law(mount, "fancher", _fancher(AXLE)[0]) if law == "fancher" else connector_law(mount, law)
    return f, {"nrmse": law_nrmse(law, AXLE)}


@functools.lru_cache(maxsize=None)
def corner_leaf_mass():
    """The leaves' consistent mass on the corner's seat and chassis coordinates
    (:func:`exleaf.geometry.leaf_mass.leaf_mass`: the leaf-stack file's leaves, the clamped
    seat's beam shape at the corner's hanger layout)."""
    from ..geometry.leaf_mass import leaf_mass
    from ..geometry.stack import load_spring

    layout = corner_spec().spring.layout
    return leaf_mass(load_spring(str(data_dir() / STACK)), layout.a, layout.b, seat="clamped")


def leaf_inertia_rms(frame: pd.DataFrame) -> float:
    """The rms [N] of the seat force's imbalance with both hangers' vertical forces: the leaves'
    inertia (the seat force is compression negative, the hanger forces on the chassis up
    positive; a massless spring's balance exactly)."""
    inertia = frame["seat_force"] + frame["front_vertical"] + frame["rear_vertical"]
    return float(np.sqrt(np.mean(inertia.to_numpy() ** 2)))


def stack_seat_acceleration(t, x) -> np.ndarray:
    """The seat acceleration [m/s², up positive] the leaf stack's solve applies on the record
    ``(t, x)``: generalized-alpha at its step and spectral radius
    (:data:`exleaf.exudyn.leafstack_free.STEP`, ``SPECTRAL_RADIUS``) on the seat path prescribed at
    the samples (:func:`exleaf.exudyn.suspension_inertia.integrator_acceleration`); the record's
    sample interval must be that step."""
    from ..exudyn.leafstack_free import SPECTRAL_RADIUS, STEP
    from ..exudyn.suspension_inertia import integrator_acceleration

    tau = np.asarray(t, dtype=float) - float(t[0])
    if abs(tau[1] - STEP) > 1e-9 * STEP:
        raise ExleafError(f"the corner's samples must be the leaf stack's step ({STEP} s) apart, got {tau[1]} s")
    return integrator_acceleration(tau, -(np.asarray(x, dtype=float) - float(x[0])), SPECTRAL_RADIUS)


def drive_connector(law, road: str, duration: float, start: float = 0.0) -> tuple[dict, dict]:
    """The corner with a connector law and the leaves' mass (:func:`corner_leaf_mass`) on
    ``road`` (the window of :func:`excitation`), the seat accelerated as the leaf stack's
    (:func:`stack_seat_acceleration`): ``(metrics, info)`` (``info`` the solve's, with ``leaf_inertia_rms`` [N],
    :func:`leaf_inertia_rms`)."""
    from ..exudyn.suspension import simulate_suspension

    t, x = excitation(road, duration, start)
    lm, acc = corner_leaf_mass(), stack_seat_acceleration(t, x)
    frame, info = simulate_suspension(
        corner_spec(), law, t, x, chassis="free", steps_per_sample=STEPS_PER_SAMPLE, leaf_mass=lm, seat_acceleration=acc
    )
    info["leaf_inertia_rms"] = leaf_inertia_rms(frame)
    return corner_metrics(frame), info


def drive_leafstack(road: str, duration: float, start: float = 0.0) -> tuple[dict, dict]:
    """The corner with the leaf stack under the free chassis on ``road`` (the window of
    :func:`excitation`): ``(metrics, info)`` (``info``: the solve's, with ``sag``,
    ``wall_time_s``, ``reduced_steps``, and ``leaf_inertia_rms`` [N], :func:`leaf_inertia_rms`)."""
    from ..exudyn.leafstack_free import leafstack_suspension_free
    from ..geometry.stack import load_spring

    spec = corner_spec()
    t, x = excitation(road, duration, start)
    stack = load_spring(str(data_dir() / STACK))
    frame, info = leafstack_suspension_free(stack, spec.spring.layout, t, x, spec.chassis.mass)
    info["leaf_inertia_rms"] = leaf_inertia_rms(frame)
    return corner_metrics(frame), info


def one_run(
    source: str, law: str, draw: int, road: str, duration: float, seed: int, max_nrmse: float, covariance: str = "fit", start: float = 0.0
) -> tuple[dict, dict]:
    """``(metrics, row)`` of one run: a parameter draw (``source="parameters"``, from the
    spring's ``covariance``), a law's nominal parameters (``"law"``) or the leaf stack
    (``"leafstack"``) on one road's window (``duration`` [s] from ``start`` [s]).  ``row``: the run's identity, its fit NRMSE and whether it is
    ``admitted`` (NRMSE at most ``max_nrmse``; the leaf stack always); a draw's also its
    ``covariance``."""
    if road not in ROADS:
        raise ExleafError(f"unknown road {road!r}; known: {', '.join(ROADS)}")
    start, duration = _check_window(start, duration)
    check_covariance(covariance)
    if source == "parameters":
        f, row = drawn_law(int(draw), int(seed), covariance)
        row["covariance"] = covariance
        law = DRAWN_LAW
    elif source == "law":
        if law not in LAWS:
            raise ExleafError(f"unknown law {law!r}; known: {', '.join(LAWS)}")
        f, row = nominal_law(law)
    elif source == LEAFSTACK:
        f, row, law = None, {"nrmse": 0.0}, LEAFSTACK
    else:
        raise ExleafError(f"unknown source {source!r}; known: {', '.join(SOURCES)}")
    if f is None:
        metrics, info = drive_leafstack(road, duration, start)
        row.update(sag=float(info["sag"]), reduced_steps=int(info["reduced_steps"]))
    else:
        metrics, info = drive_connector(f, road, duration, start)
    row.update(
        leaf_inertia_rms=info["leaf_inertia_rms"],
        source=source,
        law=law,
        draw=int(draw) if source == "parameters" else -1,
        road=road,
        duration_s=duration,
        start_s=start,
        admitted=bool(source == LEAFSTACK or row["nrmse"] <= float(max_nrmse)),
        solve_wall_time_s=float(info["wall_time_s"]),
    )
    metrics["nrmse"] = row.pop("nrmse")
    return metrics, row


def summary(runs: pd.DataFrame, metrics=METRICS) -> tuple[pd.DataFrame, dict]:
    """Bands per road and metric with the leaf stack as the reference.

    The leaf stack's runs (``source`` :data:`LEAFSTACK`) become the reference law of
    :func:`exleaf.analysis.spread.spread_table` (left out of the band); the band is the total
    one of the draws and the admitted laws.
    """
    r = runs.copy()
    stack = r["source"] == LEAFSTACK
    r.loc[stack, "source"], r.loc[stack, "law"], r.loc[stack, "admitted"] = "law", LEAFSTACK, True
    return spread_.spread_table(r, DRAWN_LAW, LEAFSTACK, metrics)


def run(config: Config = Config(), data=None) -> Result:
    """Every run of ``config`` in this process (``data`` is not used).

    Returns
    -------
    Result
        ``tables``: ``runs`` (one row per run) and ``summary`` (:func:`summary`);
        ``metrics``: ``coverage`` (its coverage dict).
    """
    c, rows = config, []
    for road in c.roads:
        cases = [("parameters", DRAWN_LAW, d) for d in range(c.draws)] + [("law", law, -1) for law in c.laws] + [(LEAFSTACK, LEAFSTACK, -1)]
        for source, law, draw in cases:
            m, row = one_run(source, law, draw, road, c.duration, c.seed, c.max_nrmse, c.covariance, c.start)
            rows.append({**row, **m})
    runs = pd.DataFrame(rows)
    table, cover = summary(runs)
    return Result(metrics={"coverage": cover}, tables={"runs": runs, "summary": table})


def stage(spec: dict) -> dict:
    """Campaign stage ``uncertainty-leafstack``: one run of :func:`one_run` from
    ``spec["options"]`` (``source``, ``law``, ``draw``, ``road``, ``duration``, ``seed``,
    ``max_nrmse``, ``start`` [s] (0 when absent) and, for a draw, ``covariance``: ``"fit"``
    when absent).

    Metrics: :data:`METRICS`, ``static_deflection`` [m] and ``nrmse`` (the run's fit NRMSE on
    the spring's records).  Row: the run's identity, ``admitted`` and the solve's wall time
    (the leaf stack also its static ``sag`` and ``reduced_steps``).  The spring, records and
    parameter files are the vehicle file's (the campaign's spring, signal and model only key
    the run).
    """
    o = spec["options"]
    return timed_run(functools.partial(one_run, start=o.get("start", 0.0)), o)


__all__ = [
    "AXLE",
    "Config",
    "DRIVE",
    "LEAFSTACK",
    "METRICS",
    "SAMPLE_RATE",
    "SOURCES",
    "corner_leaf_mass",
    "corner_metrics",
    "corner_spec",
    "drawn_law",
    "drive_connector",
    "drive_leafstack",
    "excitation",
    "leaf_inertia_rms",
    "nominal_law",
    "one_run",
    "run",
    "stack_seat_acceleration",
    "stage",
    "summary",
]
