r"""The truck's equations of motion in small-angle coordinates (pure numpy).

The vehicle of :mod:`exleaf.exudyn.vehicle`: a rigid chassis and two solid axles, each axle
guided relative to the chassis so that only its heave ``u`` along the chassis' vertical axis
and its roll ``ρ`` about the chassis' longitudinal axis are free.  Its ten coordinates are
displacements from the static equilibrium (SI units):

- chassis ``x, y, z`` of the centre of gravity [m] and ``roll φ, pitch θ, yaw ψ`` [rad]
  (Tait–Bryan angles about x, y, z: ``A = R_x(φ) R_y(θ) R_z(ψ)``);
- per spring the seat lift ``s`` [m]: the axle seat's displacement towards the chassis along
  the chassis' vertical axis, ``s_L = u + y_s ρ``, ``s_R = u − y_s ρ`` (``y_s`` half the
  spring track; left is ``+y``).

Why these coordinates: a spring's deflection is then one coordinate.  Exactly,
``δ = δ0 − u − y_s sin ρ`` (the seat points and the spring's line of action are fixed in the
chassis and the axle, so the chassis' own motion drops out), i.e. ``δ = δ0 − s`` up to
``y_s (ρ − sin ρ) ≈ y_s ρ³/6`` (below 1e-5 m at 0.05 rad).  The same holds for the dampers
beside the springs.  A wheel centre's height is, to first order, a fixed linear combination of
the coordinates (:attr:`SmallAngleModel.wheel_rows`).

The model is the vehicle's motion linearised about its static equilibrium, the springs,
dampers and tyres kept whole (force laws of their own coordinate): the mass matrix is the one
at the equilibrium, and the equilibrium's loads on turned lever arms give a constant geometric
stiffness (:attr:`SmallAngleModel.geometric_stiffness`): the wheel loads act below the chassis'
centre of gravity, so a roll or pitch of the chassis moves them sideways under it and the
weight tips the chassis further, ``−Σ W_a h_a`` per radian (``W_a`` the chassis load on axle
``a``, ``h_a`` the height of the centre of gravity above the axle centre): for the truck of
``data/vehicle/truck_4x2.json`` −79 kN·m/rad against a roll stiffness of springs and tyres of
505 kN·m/rad.  Neglected: the change of the mass matrix with the angles, the
velocity-squared terms and the higher-order terms of the heights, all of the order of the
angles relative to what is kept (the truck rolls up to ±0.05 rad on ISO class C at 20 m/s).
Nothing in the model turns with the angles, so it is linear in its coordinates: Newton
converges in one iteration wherever the springs and tyres are linear.

Horizontal and roll restraint
-----------------------------
The leaf springs' vertical rates act on the seat lifts and the tyres' radial rates on the wheel
heights; the rest of the truck's stiffness is linear and constant
(:attr:`SmallAngleModel.restraint_stiffness`, with :attr:`SmallAngleModel.restraint_damping`),
so that every coordinate has one (:func:`linear_stiffness`, :func:`modes`):

- each tyre's lateral and longitudinal stiffness and damping at its contact point (below the
  wheel centre by the loaded radius, at half the track), whose horizontal motion is, to first
  order, a fixed linear combination of the coordinates (:attr:`SmallAngleModel.contact_rows`):
  they hold ``x``, ``y`` and the yaw, and the lateral ones the roll about a roll axis near the
  ground instead of the centre of gravity;
- the springs' lateral stiffness, in series with the tyre's lateral stiffness of the same side
  (the axle follows the chassis sideways in this model: the guides are rigid, so the axle's
  lateral mass moves with the chassis and the two compliances add);
- the springs' roll stiffness beyond their vertical rates (the leaves' twist and lateral
  bending), about the roll centre at the spring seats: a moment ``−k_roll·ρ`` on the axle's
  roll ``ρ = (s_L − s_R)/(2 y_s)`` relative to the chassis, and its reaction on the chassis.

Seat accelerations
------------------
The seat's vertical acceleration is evaluated to second order in the angles
(:meth:`SmallAngleModel.point_acceleration`); its longitudinal and lateral ones to first order
in the chassis frame, as an accelerometer on the seat reads them: with the weight's share that
the tilt puts on those axes, ``−g·θ`` (x) and ``+g·φ`` (y)
(:meth:`SmallAngleModel.point_horizontal_acceleration`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .suspension import GRAVITY
from .vehicle import AXLES, VehicleSpec, static_tyre_deflection

#: The chassis' coordinates, then one seat lift per spring (axle, side).
CHASSIS_COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")
SIDES = (("left", 1.0), ("right", -1.0))
SPRINGS = tuple((axle, side) for axle in AXLES for side, _ in SIDES)
COORDINATES = CHASSIS_COORDINATES + tuple(f"s_{axle}_{side}" for axle, side in SPRINGS)


@dataclass(frozen=True)
class SmallAngleModel:
    """Constant matrices of the vehicle in :data:`COORDINATES` (see the module notes).

    Attributes
    ----------
    mass_matrix : ndarray (10, 10)
        [kg, kg·m, kg·m²] at the static equilibrium.
    geometric_stiffness : ndarray (10, 10)
        [N/m, N, N·m]: the equilibrium loads' second-order potential (in the angles only).
    gravity : ndarray (10,)
        Generalised weight [N, N·m] (balanced at the start by the springs' and tyres' loads).
    seat_index : dict
        ``{(axle, side): coordinate index}`` of each spring's seat lift.
    wheel_rows : dict
        ``{(axle, side): row}``: the wheel centre's height change [m] is ``row · q``.
    centre : ndarray (3,)
        The chassis' centre of gravity at rest [m] (front axle at ``x = 0``, ground at ``z = 0``).
    restraint_stiffness, restraint_damping : ndarray (10, 10)
        [N/m, N, N·m; N·s/m, …]: the tyres' horizontal and the springs' lateral and roll
        restraint (module notes).
    contact_rows : dict
        ``{(axle, side): (2, 10) array}``: the tyre contact point's longitudinal and lateral
        displacement [m] are ``rows @ q``.
    """

    mass_matrix: np.ndarray
    geometric_stiffness: np.ndarray
    gravity: np.ndarray
    seat_index: dict
    wheel_rows: dict
    centre: np.ndarray
    restraint_stiffness: np.ndarray = None
    restraint_damping: np.ndarray = None
    contact_rows: dict = None

    @property
    def stiffness_matrix(self) -> np.ndarray:
        """The constant stiffness of the model [N/m, N, N·m]: geometric plus restraint."""
        return self.geometric_stiffness + self.restraint_stiffness

    def point_horizontal_acceleration(self, point, q, q_tt) -> tuple:
        """Longitudinal and lateral acceleration [m/s²] of a chassis point in the chassis frame,
        to first order, with the tilt's share of the weight (module notes); per row of ``q``,
        ``q_tt`` (…, 10).  ``point`` from the centre of gravity in the chassis frame [m]."""
        q, q_tt = np.asarray(q, dtype=float), np.asarray(q_tt, dtype=float)
        rows = np.zeros((2, len(COORDINATES)))
        rows[:, 0:2] = np.eye(2)
        rows[:, 3:6] = -_cross_matrix(np.asarray(point, dtype=float))[:2]
        a = q_tt @ rows.T
        return a[..., 0] - GRAVITY * q[..., 4], a[..., 1] + GRAVITY * q[..., 3]

    def point_row(self, point) -> np.ndarray:
        """Row [m per coordinate] of the height change of a chassis point, to first order.

        ``point`` in the chassis frame from the centre of gravity [m].
        """
        row = np.zeros(len(COORDINATES))
        row[2:5] = [1.0, float(point[1]), -float(point[0])]
        return row

    def point_height(self, point, q) -> np.ndarray:
        """Height change [m] of a chassis point to second order in the angles, per row of ``q`` (…, 10)."""
        q = np.asarray(q, dtype=float)
        angles = q[..., 3:6]
        H = height_hessian(point)
        return q @ self.point_row(point) + 0.5 * np.einsum("...i,ij,...j->...", angles, H, angles)

    def point_acceleration(self, point, q, q_t, q_tt) -> np.ndarray:
        """Vertical acceleration [m/s²] of a chassis point to second order, per row of ``q, q_t, q_tt``."""
        H = height_hessian(point)
        a, a_t, a_tt = (np.asarray(v, dtype=float)[..., 3:6] for v in (q, q_t, q_tt))
        return np.asarray(q_tt) @ self.point_row(point) + np.einsum("...i,ij,...j->...", a_t, H, a_t) + np.einsum("...i,ij,...j->...", a, H, a_tt)


def _cross_matrix(v) -> np.ndarray:
    """``[v]×``: ``[v]× w = v × w``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def height_hessian(v) -> np.ndarray:
    """Second derivatives of ``(A v)_z`` by the chassis angles (φ, θ, ψ) at zero [m/rad²].

    With ``A = R_x(φ) R_y(θ) R_z(ψ)``: ``∂²A/∂α_i² = [e_i]×²`` and ``∂²A/∂α_i∂α_j = [e_i]×[e_j]×``
    (``i < j``, the factors in the rotation order) at zero.
    """
    e = np.eye(3)
    H = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            a, b = min(i, j), max(i, j)
            H[i, j] = (_cross_matrix(e[a]) @ _cross_matrix(e[b]) @ np.asarray(v, dtype=float))[2]
    return H


def small_angle_model(spec: VehicleSpec) -> SmallAngleModel:
    """The constant matrices of ``spec``'s vehicle at its static equilibrium."""
    n = len(COORDINATES)
    seat_index = {key: len(CHASSIS_COORDINATES) + i for i, key in enumerate(SPRINGS)}
    x_axle = {"front": 0.0, "rear": -spec.wheelbase}
    z_axle = {axle: spec.axles[axle].wheel_radius - static_tyre_deflection(spec, axle) for axle in AXLES}
    centre = np.array([-spec.cg_from_front, 0.0, spec.cg_height])
    ch = spec.chassis
    # velocity of the centre of gravity and angular velocity (rates of the angles at zero)
    L_c = np.zeros((3, n))
    L_c[:, 0:3] = np.eye(3)
    R_c = np.zeros((3, n))
    R_c[:, 3:6] = np.eye(3)
    M = ch.mass * L_c.T @ L_c + R_c.T @ np.diag(ch.inertia) @ R_c
    gravity = -GRAVITY * ch.mass * L_c[2]
    # the axles' weights and the tyres' static loads, on lever arms turned with the chassis
    K = np.zeros((n, n))
    K_r, C_r = np.zeros((n, n)), np.zeros((n, n))
    wheel_rows, contact_rows = {}, {}
    for axle in AXLES:
        ax = spec.axles[axle]
        lever = np.array([x_axle[axle], 0.0, z_axle[axle]]) - centre  # centre of gravity -> axle centre
        half = 0.5 * ax.spring_track
        iL, iR = seat_index[axle, "left"], seat_index[axle, "right"]
        heave = np.zeros(n)
        heave[[iL, iR]] = 0.5
        roll = np.zeros(n)
        roll[[iL, iR]] = 0.5 / half, -0.5 / half
        # axle centre: v = v_c + ω_c × lever + u̇ e_z;  ω = ω_c + ρ̇ e_x
        L_a = L_c - _cross_matrix(lever) @ R_c + np.outer([0.0, 0.0, 1.0], heave)
        R_a = R_c + np.outer([1.0, 0.0, 0.0], roll)
        M += ax.body.mass * L_a.T @ L_a + R_a.T @ np.diag(ax.body.inertia) @ R_a
        gravity -= GRAVITY * ax.body.mass * L_a[2]
        K[3:6, 3:6] += ax.body.mass * GRAVITY * height_hessian(lever)
        tyre_load = ax.tyre.stiffness * static_tyre_deflection(spec, axle)
        tyre = ax.tyre
        k_lat = _series(tyre.lateral_stiffness, ax.spring_lateral_stiffness)
        K_r += ax.spring_roll_stiffness * np.outer(roll, roll)
        for side, sign in SIDES:
            to_wheel = lever + [0.0, sign * 0.5 * ax.track, 0.0]
            K[3:6, 3:6] -= tyre_load * height_hessian(to_wheel)
            wheel_rows[axle, side] = L_c[2] - _cross_matrix(to_wheel)[2] @ R_c + heave + sign * 0.5 * ax.track * roll
            # the contact point: below the wheel centre by its height above the ground
            rows = (L_a - _cross_matrix([0.0, sign * 0.5 * ax.track, -z_axle[axle]]) @ R_a)[:2]
            contact_rows[axle, side] = rows
            for row, k, c in ((rows[0], tyre.longitudinal_stiffness, tyre.longitudinal_damping), (rows[1], k_lat, tyre.lateral_damping)):
                K_r += k * np.outer(row, row)
                C_r += c * np.outer(row, row)
    return SmallAngleModel(M, K, gravity, seat_index, wheel_rows, centre, K_r, C_r, contact_rows)


def _series(k_tyre: float, k_spring: float) -> float:
    """Stiffness [N/m] of a tyre and a spring in series; a spring of 0 is rigid."""
    if k_spring <= 0.0 or k_tyre <= 0.0:
        return k_tyre
    return 1.0 / (1.0 / k_tyre + 1.0 / k_spring)


def linear_stiffness(spec: VehicleSpec, model: SmallAngleModel, spring_rates: dict) -> np.ndarray:
    """The truck's whole stiffness matrix [N/m, N, N·m] linearised at rest: the model's constant
    one, each spring's rate on its seat lift and each tyre's radial stiffness on its wheel height.

    ``spring_rates``: ``{axle: rate [N/m]}`` of one spring (e.g. the secant rate of
    :func:`exleaf.descriptions.vehicle.static_ride`).
    """
    K = model.stiffness_matrix.copy()
    for (axle, side), i in model.seat_index.items():
        K[i, i] += float(spring_rates[axle])
        w = model.wheel_rows[axle, side]
        K += spec.axles[axle].tyre.stiffness * np.outer(w, w)
    return K


def modes(model: SmallAngleModel, stiffness: np.ndarray) -> list:
    """Undamped modes of ``model``'s mass matrix on ``stiffness``, lowest first.

    Returns
    -------
    list of dict
        ``{"frequency_hz", "coordinate", "name", "shape"}``: the eigenvalues of ``M⁻¹K`` as
        frequencies (``nan`` for a negative eigenvalue), the coordinate of :data:`COORDINATES`
        with the largest share of the mode's kinetic energy, the coordinates with at least a
        fifth of it joined by ``+`` (largest first), the mode shape (10,).
    """
    M = model.mass_matrix
    lam, vec = np.linalg.eig(np.linalg.solve(M, stiffness))
    order = np.argsort(lam.real)
    out = []
    for i in order:
        shape = vec[:, i].real
        energy = np.abs(shape * (M @ shape))
        energy = energy / energy.sum()
        big = [COORDINATES[j] for j in np.argsort(-energy) if energy[j] >= 0.2]
        out.append(
            {
                "frequency_hz": float(np.sqrt(lam[i].real) / (2 * np.pi)) if lam[i].real > 0 else float("nan"),
                "coordinate": COORDINATES[int(np.argmax(energy))],
                "name": " + ".join(big),
                "shape": shape,
            }
        )
    return out


__all__ = [
    "CHASSIS_COORDINATES",
    "COORDINATES",
    "SIDES",
    "SPRINGS",
    "SmallAngleModel",
    "height_hessian",
    "linear_stiffness",
    "modes",
    "small_angle_model",
]
