"""Write the example inputs of the README: ``python data/examples/make_examples.py``.

``displacement_random.csv``: columns ``time`` [s], ``displacement`` [m] (compression negative),
the rig's band-limited random signal (``exleaf.analysis.signals.named_signal("random", ...)``, seed 3)
over the multileaf spring's working range, 30 s at 5 Hz.  It carries no force: it is an input
for ``exleaf simulate``.

``curves_progressive.csv``: columns ``displacement`` [m], ``loading_force``, ``unloading_force``
[N], the envelopes of the progressive spring kept aside for checks (``exleaf.experiments.aside``,
``E(x) = k·x + c·x·|x|``) tabulated at eight deflections: an input for ``exleaf envelope``.
"""

import json
from pathlib import Path

import numpy as np
import pandas as pd

from exleaf.analysis.signals import random_signal
from exleaf.experiments.aside import ASIDE_SPRINGS
from exleaf.io import write_csv

HERE = Path(__file__).resolve().parent
SPRING = HERE.parent / "springs" / "multileaf.json"


def main() -> None:
    x_min, x_max = json.loads(SPRING.read_text())["working_range"]
    sig = random_signal(x_min, x_max, duration=30.0, fs=5.0, seed=3)
    write_csv(pd.DataFrame({"time": sig.time, "displacement": sig.displacement}), HERE / "displacement_random.csv")
    p = ASIDE_SPRINGS["progressive"][0]
    x = np.linspace(-0.12, -0.015, 8)
    write_csv(
        pd.DataFrame({"displacement": x, "loading_force": p.k_L * x + p.c_L * x * np.abs(x), "unloading_force": p.k_UL * x + p.c_UL * x * np.abs(x)}),
        HERE / "curves_progressive.csv",
    )


if __name__ == "__main__":
    main()
