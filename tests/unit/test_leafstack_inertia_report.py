"""The leaf-inertia entry of the leaf-stack report: the stack's and the nominal connector's rms per road."""

import numpy as np
import pandas as pd

from exleaf.campaign.uncertainty_leafstack_report import REFERENCE, _leaf_inertia


def test_the_stack_and_the_nominal_connector_per_road():
    runs = pd.DataFrame(
        [
            {"source": "law", "law": REFERENCE, "road": "r1", "leaf_inertia_rms": 300.0, "del_seat_force": 3000.0},
            {"source": "law", "law": "epls", "road": "r1", "leaf_inertia_rms": 200.0, "del_seat_force": 2900.0},
            {"source": "law", "law": "masing", "road": "r1", "leaf_inertia_rms": 250.0, "del_seat_force": 2800.0},
            {"source": "parameters", "law": "epls", "road": "r1", "leaf_inertia_rms": 210.0, "del_seat_force": 2950.0},
            {"source": "law", "law": REFERENCE, "road": "r2", "leaf_inertia_rms": 400.0, "del_seat_force": 8000.0},
            {"source": "law", "law": "epls", "road": "r2", "leaf_inertia_rms": np.nan, "del_seat_force": 7000.0},
        ]
    )
    out = _leaf_inertia(runs)
    assert out["r1"] == {"rms": 300.0, "of_seat_force_del": 0.1, "connector": 200.0}
    assert out["r2"] == {"rms": 400.0, "of_seat_force_del": 0.05}  # a massless connector's run: no entry
    assert _leaf_inertia(runs.drop(columns="leaf_inertia_rms")) == {}
