"""The records the network rung learns from and is judged on, and the EPLS it is compared with.

The high-fidelity leaf-stack rig's records in ``data/rig`` (or the user's folder):
``<spring>_outer``, ``_signal1``, ``_random`` and the frequency variants ``<spring>_outer_f<ratio>``.
Without the frequency variants the measured outer loop on a compressed time axis stands in
for them (the quasi-static rig spring is rate independent, seed Ch. 2); without the rig
records an EPLS stand-in with sensor noise stands in for all of them, and the source says so.
"""

from __future__ import annotations

import re

import numpy as np

from ...analysis.signals import named_signal
from ...errors import ExleafError
from ...fit.identify import identify
from ...fit.training import Record
from ...laws import EPLS
from ...params import EPLSParams
from ...paths import shown_path
from .. import load_record, record_path

#: EPLS stand-in for the rig records (and the generator of ``exleaf train``'s timing record).
STAND_IN = EPLSParams("elastic-nonlinear", k=2.4e6, k_L=0.9e6, k_UL=0.75e6, yield_fraction=0.87, source="exleaf study 04 stand-in")
#: Working range of the stand-in [m].
STAND_IN_RANGE = (-0.12, -0.02)
#: Displacement [m] and force [N] noise standard deviations of the stand-in.
SENSOR_NOISE = (1e-5, 50.0)
#: Frequency ratios of the stand-in variants (and of the time-compressed measured outer loop).
FREQ_FALLBACK = (2.0, 4.0, 8.0)
#: The records every case needs (the frequency variants come on top).
BASE_RECORDS = ("outer", "signal1", "random")


def _record_from_frame(df, name: str) -> Record:
    return Record(df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy(), name)


def measured_records(spring: str, user_data=None) -> tuple[dict, str]:
    """``(records, source)``: name -> Record for ``outer``, ``signal1``, ``random``, ``outer_f<r>``.

    Parameters
    ----------
    spring : str
        Record name prefix, e.g. ``"multileaf_normal"``.
    user_data : str or Path, optional
        Folder of the user's records (default ``data/rig``).
    """
    if all(record_path(f"{spring}_{n}", user_data).is_file() for n in BASE_RECORDS):
        recs = {n: _record_from_frame(load_record(f"{spring}_{n}", user_data), n) for n in BASE_RECORDS}
        folder = record_path(f"{spring}_outer", user_data).parent
        for path in sorted(folder.glob(f"{spring}_outer_f*.csv")):
            m = re.fullmatch(rf"{re.escape(spring)}_outer_f([0-9.]+)\.csv", path.name)
            if m:
                name = f"outer_f{float(m.group(1)):g}"
                recs[name] = _record_from_frame(load_record(path.stem, user_data), name)
        source = f"{'your records' if user_data else 'leaf-stack rig records'} {spring}_*.csv in {shown_path(folder)}"
        if not any(n.startswith("outer_f") for n in recs):
            o = recs["outer"]
            for r in FREQ_FALLBACK:
                recs[f"outer_f{r:g}"] = o._replace(time=o.time / r, name=f"outer_f{r:g}")
            ratios = ", ".join(f"{r:g}" for r in FREQ_FALLBACK)
            source += (
                f"; no frequency variants in the folder, so outer_f{{{ratios}}} "
                "are the measured outer loop on a time axis divided by the ratio, force unchanged "
                "(the quasi-static rig spring is rate independent, seed Ch. 2)"
            )
        return recs, source
    if user_data:  # a user's folder never silently gives way to the stand-in
        lacking = [f"{spring}_{n}.csv" for n in BASE_RECORDS if not record_path(f"{spring}_{n}", user_data).is_file()]
        raise ExleafError(f"--data {user_data} misses {', '.join(lacking)}")
    law = EPLS(STAND_IN)
    rng = np.random.default_rng(2026)
    recs = {}
    for n in BASE_RECORDS + tuple(f"outer_f{r:g}" for r in FREQ_FALLBACK):
        sig = named_signal(n, *STAND_IN_RANGE)
        F = law.simulate(sig.displacement)
        recs[n] = Record(sig.time, sig.displacement + rng.normal(0, SENSOR_NOISE[0], F.size), F + rng.normal(0, SENSOR_NOISE[1], F.size), n)
    return recs, (
        "STAND-IN (rig records absent): EPLS elastic-nonlinear k=2.4e6, k_L=0.9e6, "
        "k_UL=0.75e6 N/m, f_y=0.87 on exleaf.analysis.signals.named_signal over [-0.12, -0.02] m, "
        "noise 10 um / 50 N"
    )


def freq_ratio(name: str) -> float:
    """Frequency ratio of a record name (``outer_f4`` -> 4.0; any other record: 1.0)."""
    return float(name[len("outer_f") :]) if name.startswith("outer_f") else 1.0


def identify_epls(outer: Record) -> tuple[EPLSParams, str]:
    """Elastic-nonlinear EPLS identified from the outer loop, and where it came from; the
    stand-in values if identification fails."""
    try:
        params, _report = identify(outer.time, outer.displacement, outer.force, "elastic-nonlinear")
        return params, "exleaf.fit.identify on the outer loop"
    except ExleafError as e:
        return STAND_IN, f"known stand-in values (identification unavailable: {e})"
