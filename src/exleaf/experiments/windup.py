"""Axle wind-up (vehicle rung): brake and traction cases on the vehicle's springs, and
the simplified wind-up model against the leaf stack under the same seat torque.

Each axle's spring gets a wind-up law (:class:`exleaf.descriptions.windup.HalfSpringWindup`: its identified
EPLS law twice, a front and a rear half about the static deflection, arms from beam theory)
and is driven by the seat torque of a 0.5 g stop from 60 km/h and of a 0.2 g launch
(:func:`exleaf.descriptions.windup.brake_stop`, :func:`~exleaf.descriptions.windup.traction_launch`); the solve is
:func:`exleaf.exudyn.windup.simulate_windup`, the hanger forces the hanger split with the couple
(:func:`exleaf.descriptions.windup.hanger_forces`).  The check (:func:`stack_check`): the leaf stack on its
rig (:func:`exleaf.exudyn.leafstack_run.run_rig`) at the spring's static deflection, its clamp
turned quasi-statically through the brake (and launch) torque, against the simplified model
under the torque and vertical seat force the stack measured.  Study 07.  No campaign stage yet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..analysis.metrics import nrmse
from ..descriptions.suspension import chassis_attachment_forces, static_deflection
from ..descriptions.vehicle import AXLES, load_vehicle
from ..descriptions.windup import HalfSpringWindup, angle_under_torque, brake_stop, hanger_forces, seat_compliances, traction_launch
from ..errors import ExleafError
from ..exudyn.leafstack_run import run_rig
from ..exudyn.windup import simulate_windup
from ..geometry.hanger_friction import HangerFriction, identify_stick_stiffness
from ..geometry.rig_layouts import load_layouts
from ..laws import EPLS
from ..paths import data_dir
from . import Result, load_record

CASES = ("brake", "traction")
#: Hanger-force channels compared with the leaf stack (vehicle frame, on the chassis).
HANGER_KEYS = ("front_longitudinal", "rear_longitudinal", "front_vertical", "rear_vertical")
VERTICAL_KEYS = ("front_vertical", "rear_vertical")
#: Load steps of the stack from a fifth of the static deflection to it, before the torque.
LOAD_STEPS = 5


@dataclass(frozen=True)
class Config:
    """The wind-up cases (defaults: study 07).

    Attributes
    ----------
    vehicle : str
        Vehicle file, relative to ``data/``.
    brake_g, launch_g : float
        Deceleration of the stop and acceleration of the launch [g].
    speed : float
        Speed at the start of the stop [m/s].
    step_size : float
        Solver step [s].
    stack_axles : tuple of str
        Axles whose spring is also run as the leaf stack under the cases' seat torque (empty:
        no stack check).
    stack_steps : int
        Quasi-static load steps of the stack per torque ramp (each case: ramp up, hold, ramp
        down).
    """

    vehicle: str = "vehicle/truck_4x2.json"
    brake_g: float = 0.5
    launch_g: float = 0.2
    speed: float = 60 / 3.6
    step_size: float = 1e-3
    stack_axles: tuple = AXLES
    stack_steps: int = 8


def hanger_friction(mount):
    """The mount's hanger friction; where the vehicle gives none, the spring file's hanger
    contact friction with a stick stiffness fitted, as study 05 fits the multi-leaf's, to the
    longitudinal hanger forces of the spring's outer-loop rig record at the mount's layout
    (``data/rig/<spring>_<layout>_outer.csv``; measured data only, not the wind-up check);
    ``None`` without friction or without a named rig layout."""
    if mount.hanger_friction is not None:
        return mount.hanger_friction
    mu = mount.stack.hangers.contact.friction
    layout = next((name for name, lay in load_layouts().items() if lay == mount.layout), None)
    if not mu > 0 or layout is None:
        return None
    name = f"{mount.stack.name}_{layout}_outer"
    ref = load_record(name, columns=("time", "displacement", "force", "front_force_x", "rear_force_x"))
    d, F = ref["displacement"].to_numpy(), ref["force"].to_numpy()

    def predict(friction):
        hf = chassis_attachment_forces(mount.geometry, d, F, friction=friction)
        return np.concatenate([hf["front_longitudinal"], hf["rear_longitudinal"]])

    measured = -np.concatenate([ref["front_force_x"].to_numpy(), ref["rear_force_x"].to_numpy()])
    k_s, _ = identify_stick_stiffness([(predict, measured)], mu)
    return HangerFriction(
        mu,
        k_s,
        source=f"mu: the hanger contact friction of the spring file; stick stiffness "
        f"fitted to the longitudinal hanger forces of the rig record {name}",
    )


def run(config: Config = Config(), data=None) -> Result:
    """Both cases on both axles, and the stack check (``data`` is not used).

    Returns
    -------
    Result
        ``metrics``: ``windup_law`` per axle (small-turn ``k``, ``k_L``, ``k_UL`` [N·m/rad], the
        halves' arms [m], the beam's ``f_vv/f_tt`` [m²], vertical seat rate ``1/f_vv`` [N/m] and
        its ratio to the identified ``k_L``; the static seat force [N] and deflection [m]), per
        case and axle ``max_angle_deg``, ``end_angle_deg`` (at the end of the run),
        ``max_torque`` [N·m], the largest change of each hanger force from the static state
        [N], the smallest vertical hanger force ``min_front_vertical``, ``min_rear_vertical``
        [N] (at or below zero the spring would lift off that hanger, which the split does not
        model: :func:`lifted_hangers` names such cases); ``stack_check`` per axle (:func:`stack_check`).  ``curves[case][axle]``: frames with ``time``, ``angle``,
        ``spring_torque``, ``torque`` and the hanger forces; ``curves["stack"][axle]``: the
        check's frame.
    """
    c = config
    spec = load_vehicle(data_dir() / c.vehicle)
    cases = {"brake": brake_stop(spec, c.brake_g, c.speed), "traction": traction_launch(spec, c.launch_g)}
    unknown = set(c.stack_axles) - set(AXLES)
    if unknown:
        raise ExleafError(f"unknown axle(s) for the stack check: {', '.join(sorted(unknown))}")
    result = Result(metrics={"vehicle": spec.name, "windup_law": {}, "cases": {}, "stack_check": {}})
    laws, static = {}, {}
    for axle in AXLES:
        mount = spec.axles[axle].spring
        if mount.stack is None:
            raise ExleafError(f"the {axle} spring has no leaf-stack description: no wind-up law")
        vertical = EPLS(mount.params)
        force = -0.5 * spec.axle_load(axle)
        static[axle] = (static_deflection(vertical, force), force)
        law = laws[axle] = HalfSpringWindup(vertical, mount.stack, mount.layout, static[axle][0])
        beam_rate = 1.0 / seat_compliances(mount.stack, mount.layout)["f_vv"]
        result.metrics["windup_law"][axle] = {
            "k": law.stiffness(mount.params.k),
            "k_L": law.stiffness(mount.params.k_L),
            "k_UL": law.stiffness(mount.params.k_UL),
            "arm_front": law.arms[0],
            "arm_rear": law.arms[1],
            "compliance_ratio": law.ratio,
            "source": f"two halves of the vertical law ({mount.params.source})",
            "beam_vertical_rate": beam_rate,
            "beam_over_identified_k_L": beam_rate / mount.params.k_L,
            "static_deflection": static[axle][0],
            "static_force": force,
        }
    peaks = {axle: [] for axle in AXLES}
    for case, load in cases.items():
        result.curves[case], result.metrics["cases"][case] = {}, {}
        for axle in AXLES:
            ax = spec.axles[axle]
            torque = 0.5 * load["force"][axle] * ax.wheel_radius
            if not np.any(torque):
                continue
            peaks[axle].append(float(torque[np.argmax(np.abs(torque))]))
            df = simulate_windup(laws[axle], 0.5 * ax.body.inertia[1], load["time"], torque, h=c.step_size)
            hf = hanger_forces(
                ax.spring.geometry,
                np.full(len(df), laws[axle].deflection),
                static[axle][1],
                df["angle"],
                df["spring_torque"],
                friction=hanger_friction(ax.spring),
            )
            for key in HANGER_KEYS:
                df[key] = hf[key]
            result.curves[case][axle] = df
            result.metrics["cases"][case][axle] = {
                "max_angle_deg": float(np.degrees(df["angle"].abs().max())),
                "end_angle_deg": float(np.degrees(df["angle"].iloc[-1])),
                "max_torque": float(df["spring_torque"].abs().max()),
                **{f"max_change_{key}": float(np.max(np.abs(df[key] - df[key].iloc[0]))) for key in HANGER_KEYS},
                **{f"min_{key}": float(df[key].min()) for key in VERTICAL_KEYS},
            }
    result.metrics["cases"]["brake"]["stop_s"] = cases["brake"]["stop"]
    result.curves["stack"] = {}
    for axle in c.stack_axles:
        metrics, frame = stack_check(spec.axles[axle].spring, laws[axle], peaks[axle], c.stack_steps)
        result.metrics["stack_check"][axle] = metrics
        result.curves["stack"][axle] = frame
    return result


def lifted_hangers(metrics: dict) -> list[str]:
    """The cases of :func:`run`'s ``metrics["cases"]`` in which a hanger's vertical force
    reaches zero (the spring would lift off it), as ``"<case>, <axle> <hanger>"``."""
    return [
        f"{case}, {axle} {key.split('_')[0]}"
        for case, per in metrics.items()
        for axle, v in per.items()
        if isinstance(v, dict)
        for key in VERTICAL_KEYS
        if v[f"min_{key}"] <= 0.0
    ]


def torque_steps(peaks, steps: int) -> np.ndarray:
    """Quasi-static seat torque history [N·m]: from 0 to each peak in ``steps`` samples, held
    for two more, back to 0 in ``steps``; the peaks one after the other."""
    if steps < 2 or not peaks:
        raise ExleafError("the stack check needs at least 2 steps per ramp and one torque peak")
    ramp = np.linspace(0.0, 1.0, steps + 1)
    shape = np.concatenate([ramp, [1.0, 1.0], ramp[::-1][1:]])
    return np.concatenate([[0.0]] + [peak * shape[1:] for peak in peaks])


def stack_check(mount, law, peaks, steps: int) -> tuple[dict, pd.DataFrame]:
    """The simplified wind-up model against the leaf stack under the same seat loads.

    The stack (the spring's leaf-stack file on its rig hangers, quasi-static) is pressed to the
    wind-up law's static deflection and its clamp turned through the angles the wind-up law gives
    for :func:`torque_steps` of ``peaks``; what it measures, the seat torque (from the static
    state) and the vertical seat force, drives the simplified model: the angle from
    :func:`~exleaf.descriptions.windup.angle_under_torque`, the hanger forces from
    :func:`~exleaf.descriptions.windup.hanger_forces` with the mount's geometry and hanger friction.

    Returns
    -------
    (dict, DataFrame)
        Metrics: ``angle_nrmse``, ``<channel>_nrmse`` for :data:`HANGER_KEYS` (also
        ``..._nrmse_frictionless``: the split without hanger friction), ``stack_energy``,
        ``model_energy`` [J] (``∫T dθ`` over the history: the loop's dissipation),
        ``energy_ratio``, ``stack_secant`` [N·m/rad] (torque over angle at the largest angle),
        ``max_torque`` [N·m], ``seat_force_change``, ``model_seat_force_change`` [N] (range of
        the vertical seat force: the stack's at its fixed deflection, the wind-up law's halves'),
        ``rig_sub_steps`` (the static solver's extra load steps where Newton struggled: the
        rig's rows are interpolated to the samples, 0 means every sample was solved as it is);
        the frame: ``step``, ``torque``, ``stack_angle``, ``model_angle``, ``seat_force``,
        ``model_seat_force`` and per channel ``stack_<channel>``, ``model_<channel>``.
    """
    target = torque_steps(peaks, steps)
    drive = angle_under_torque(law, target)
    delta = law.deflection
    # pressed down in LOAD_STEPS steps first (the rig's ramp from the free spring to a first
    # sample takes steps no larger than the signal's largest one: held still, hundreds)
    load = np.linspace(0.2 * delta, delta, LOAD_STEPS)
    x = np.concatenate([load[:-1], np.full(target.size, float(delta))])
    t = np.arange(x.size, dtype=float)
    rig, info = run_rig(mount.stack, mount.layout, t, x, return_info=True, seat_rotation=np.concatenate([np.zeros(LOAD_STEPS - 1), drive]))
    rig = rig.iloc[LOAD_STEPS - 1 :].reset_index(drop=True)
    t = t[: target.size]
    torque = (rig["seat_torque"] - rig["seat_torque"].iloc[0]).to_numpy()
    stack = {
        "front_vertical": rig["front_force_y"],
        "rear_vertical": rig["rear_force_y"],
        "front_longitudinal": -rig["front_force_x"],
        "rear_longitudinal": -rig["rear_force_x"],
    }
    angle = angle_under_torque(law, torque)
    seat = (mount.geometry, rig["displacement"].to_numpy(), rig["force"].to_numpy(), angle, torque)
    model = hanger_forces(*seat, friction=hanger_friction(mount))
    bare = hanger_forces(*seat)
    state, model_force = law.initial_state(0.0), np.empty(angle.size)
    for i, theta in enumerate(angle):
        _, state, model_force[i] = law.forces(theta, state)
    frame = pd.DataFrame(
        {
            "step": t,
            "torque": torque,
            "stack_angle": rig["seat_rotation"],
            "model_angle": angle,
            "seat_force": rig["force"],
            "model_seat_force": model_force,
        }
    )
    metrics = {"angle_nrmse": nrmse(frame["stack_angle"], angle)}
    for key in HANGER_KEYS:
        frame[f"stack_{key}"], frame[f"model_{key}"] = stack[key].to_numpy(), model[key]
        metrics[f"{key}_nrmse"] = nrmse(stack[key], model[key])
        metrics[f"{key}_nrmse_frictionless"] = nrmse(stack[key], bare[key])
    e_stack = float(np.trapezoid(torque, frame["stack_angle"]))
    e_model = float(np.trapezoid(torque, angle))
    i = int(np.argmax(np.abs(drive)))
    metrics.update(
        stack_energy=e_stack,
        model_energy=e_model,
        energy_ratio=e_model / e_stack,
        stack_secant=float(torque[i] / frame["stack_angle"].iloc[i]),
        max_torque=float(np.max(np.abs(torque))),
        seat_force_change=float(np.ptp(rig["force"])),
        model_seat_force_change=float(np.ptp(model_force)),
        rig_sub_steps=info["solver_steps"] - info["load_steps"] - 1,
    )
    return metrics, frame
