"""A leaf spring in your own Exudyn model: a quarter vehicle built with Exudyn's own items.

Two mass points (Exudyn ``NodePoint`` + ``MassPoint``: the axle and the chassis corner), a
native tyre spring (``ObjectConnectorCoordinateSpringDamper``) between the ground and the axle,
gravity, and a road that pushes the tyre up and down.  Between axle and chassis sits one
exleaf leaf spring, added by :func:`exleaf.exudyn.add_leaf_spring` on the two vertical
coordinates: once with the EPLS law of ``data/params/multileaf_epls.json`` and once with a
small rate-independent network trained here on two rig records (``exleaf train`` writes the same kind
of file).  Both run as compiled (C++ symbolic) connectors.

Sensors read the spring force and deflection during the solve; the hanger forces are the
statically equivalent split of that force on the spring's hangers
(:func:`exleaf.descriptions.suspension.chassis_attachment_forces`, the multi-leaf spring on
knife-edge hangers).  The figure goes to ``out/own_model.png`` (``--out`` to change;
``out/`` is in .gitignore).

Run from the checkout's root: ``.venv/bin/python examples/own_model.py`` (about 20 s).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: the figure goes to a file
import exudyn as exu  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from exudyn import itemInterface as ii  # noqa: E402

from exleaf.descriptions.suspension import chassis_attachment_forces  # noqa: E402
from exleaf.exudyn import add_leaf_spring  # noqa: E402
from exleaf.fit.training import Record, TrainingOptions, train_network  # noqa: E402
from exleaf.geometry.hanger import geometry_for_spring, load_hangers  # noqa: E402
from exleaf.geometry.stack import load_spring  # noqa: E402
from exleaf.laws.registry import load_law  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"
G = 9.81
CHASSIS_MASS, AXLE_MASS = 3000.0, 400.0  # [kg]
TYRE_STIFFNESS, TYRE_DAMPING = 2.0e6, 2.0e3  # [N/m], [N s/m]
ROAD_AMPLITUDE, ROAD_FREQUENCY = 0.015, 1.5  # [m], [Hz]
END_TIME, STEP = 3.0, 1e-3  # [s]


def quarter_vehicle(law, x_static: float, end_time: float = END_TIME):
    """The model with ``law`` as its leaf spring, solved; returns time, deflection, force [s, m, N]."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    x_tyre = -(CHASSIS_MASS + AXLE_MASS) * G / TYRE_STIFFNESS
    ground = mbs.AddNode(ii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    axle = mbs.AddNode(ii.NodePoint(referenceCoordinates=[0.0, 0.0, 0.0], initialCoordinates=[0.0, 0.0, x_tyre]))
    chassis = mbs.AddNode(ii.NodePoint(referenceCoordinates=[0.0, 0.0, 0.5], initialCoordinates=[0.0, 0.0, x_tyre + x_static]))
    for node, mass in ((axle, AXLE_MASS), (chassis, CHASSIS_MASS)):
        mbs.AddObject(ii.MassPoint(mass=mass, nodeNumber=node))
    m_ground = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=2))
    m_axle = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=axle, coordinate=2))  # vertical coordinates
    m_chassis = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=chassis, coordinate=2))
    mbs.AddObject(ii.ObjectConnectorCoordinateSpringDamper(markerNumbers=[m_ground, m_axle], stiffness=TYRE_STIFFNESS, damping=TYRE_DAMPING))
    mbs.AddLoad(ii.LoadCoordinate(markerNumber=m_axle, load=-AXLE_MASS * G))
    mbs.AddLoad(ii.LoadCoordinate(markerNumber=m_chassis, load=-CHASSIS_MASS * G))
    w = 2.0 * np.pi * ROAD_FREQUENCY

    def road(mbs, t, load):  # the tyre following r(t) = A sin(wt): k_t r + c_t r'
        return TYRE_STIFFNESS * ROAD_AMPLITUDE * np.sin(w * t) + TYRE_DAMPING * ROAD_AMPLITUDE * w * np.cos(w * t)

    mbs.AddLoad(ii.LoadCoordinate(markerNumber=m_axle, load=0.0, loadUserFunction=road))

    # the leaf spring: deflection = q_chassis - q_axle (compression negative), at rest at x_static
    spring = add_leaf_spring(mbs, law, markers=[m_axle, m_chassis], x0=x_static, compiled=True)
    force = mbs.AddSensor(ii.SensorObject(objectNumber=spring.object, outputVariableType=spring.force_output, storeInternal=True))
    deflection = mbs.AddSensor(
        ii.SensorObject(objectNumber=spring.object, outputVariableType=exu.OutputVariableType.Displacement, storeInternal=True)
    )
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime = end_time
    ss.timeIntegration.numberOfSteps = int(round(end_time / STEP))
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = STEP
    mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    F = mbs.GetSensorStoredData(force)
    x = mbs.GetSensorStoredData(deflection)
    return F[:, 0], x[:, 1] - spring.free_length, F[:, 1]


def small_network():
    """A rate-independent 3-15-1 network (the seed's §5 best) trained on two rig records (a few seconds; ``exleaf train`` makes
    the same kind of model file, which :func:`load_law` reads)."""
    records = []
    for name in ("multileaf_normal_outer", "multileaf_normal_random"):
        df = pd.read_csv(DATA / "rig" / f"{name}.csv")
        records.append(Record(df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy(), name))
    law, _ = train_network(
        records,
        kind="rate-independent",
        architecture="3-15-1",
        reversal_tolerance="auto",
        options=TrainingOptions(restarts=1, max_epochs=40, max_samples=1500),
        source="examples/own_model.py",
    )
    return law


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out", help="folder of the figure and the CSV (default out/)")
    p.add_argument("--end-time", type=float, default=END_TIME, help=f"simulated time [s] (default {END_TIME:g})")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    epls = load_law(DATA / "params" / "multileaf_epls.json")
    x_static = -CHASSIS_MASS * G / epls.params.k_L  # on the loading envelope
    geometry = geometry_for_spring(load_spring("multileaf"), load_hangers(DATA / "hangers" / "knife_normal.json"))
    rows = []
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for label, law in (("EPLS (compiled)", epls), ("rate-independent network 3-15-1 (compiled)", small_network())):
        t, x, F = quarter_vehicle(law, x_static, args.end_time)
        hangers = chassis_attachment_forces(geometry, x, F)
        rows.append(
            pd.DataFrame(
                {
                    "model": label,
                    "time": t,
                    "deflection": x,
                    "force": F,
                    "front_vertical": hangers["front_vertical"],
                    "rear_vertical": hangers["rear_vertical"],
                }
            )
        )
        axes[0].plot(x * 1e3, F / 1e3, lw=0.8, label=label)
        axes[1].plot(t, hangers["front_vertical"] / 1e3, lw=0.8, label=f"{label}, front")
        axes[1].plot(t, hangers["rear_vertical"] / 1e3, lw=0.8, ls="--", label=f"{label}, rear")
        axes[2].plot(t, F / 1e3, lw=0.8, label=label)
        print(
            f"{label}: force {F.min() / 1e3:.1f} .. {F.max() / 1e3:.1f} kN, front hanger "
            f"{hangers['front_vertical'].min() / 1e3:.1f} .. {hangers['front_vertical'].max() / 1e3:.1f} kN"
        )
    axes[0].set(xlabel="deflection [mm]", ylabel="spring force [kN]", title="leaf spring in the quarter vehicle")
    axes[1].set(xlabel="time [s]", ylabel="vertical hanger force on the chassis [kN]", title="hanger forces")
    axes[2].set(xlabel="time [s]", ylabel="spring force [kN]", title="force from the sensor")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "own_model.png", dpi=120)
    pd.concat(rows).to_csv(out / "own_model.csv", index=False)
    print(f"figure: {out / 'own_model.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
