"""Network model files: JSON (weights as lists of floats that round-trip exactly) or ``.npz``
(weights as arrays, the rest as a JSON string); never pickle.  Read by
:mod:`exleaf.laws.registry`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import ExleafError
from .network import (
    FORMAT_VERSION,
    MODEL_RATE_INDEPENDENT,
    MODEL_RECURRENT,
    MODEL_VELOCITY,
    NETWORK_MODELS,
    ForceBand,
    NetworkLaw,
    RecurrentNetworkPair,
    TurningPointNetwork,
    VelocityNetwork,
)
from .network_mlp import MLP

_SPEC_KEYS = {
    MODEL_VELOCITY: {"velocity_window"},
    MODEL_RATE_INDEPENDENT: {"reversal_tolerance", "force_band"},
    MODEL_RECURRENT: {"k0", "sample_interval"},
}
_NET_NAMES = {MODEL_VELOCITY: ("network",), MODEL_RATE_INDEPENDENT: ("network",), MODEL_RECURRENT: ("loading", "unloading")}
_COMMON_KEYS = {"model", "format", "inputs", "networks", "source", "training"}


def network_from_dict(d: dict, thetas: dict | None = None) -> NetworkLaw:
    """Build a network law from its JSON dict (``thetas`` overrides weights, for ``.npz``)."""
    if not isinstance(d, dict):
        raise ExleafError("network file must hold a JSON object")
    model = d.get("model")
    if model not in NETWORK_MODELS:
        raise ExleafError(f"unknown network model {model!r}; known: {', '.join(NETWORK_MODELS)}")
    if d.get("format", FORMAT_VERSION) != FORMAT_VERSION:
        raise ExleafError(f"network file format {d.get('format')!r} not supported (expected {FORMAT_VERSION})")
    unknown = sorted(set(d) - _COMMON_KEYS - _SPEC_KEYS[model])
    if unknown:
        raise ExleafError(f"unknown key(s) for model {model!r}: {', '.join(unknown)}")
    entries = d.get("networks")
    if not isinstance(entries, dict) or set(entries) != set(_NET_NAMES[model]):
        raise ExleafError(f"model {model!r} needs networks {', '.join(_NET_NAMES[model])}")
    thetas = thetas or {}
    nets = {k: MLP.from_dict(entries[k], thetas.get(k)) for k in _NET_NAMES[model]}
    meta = {"source": d.get("source", ""), "training": d.get("training") or {}}
    if model == MODEL_VELOCITY:
        return VelocityNetwork(nets["network"], d.get("velocity_window", 4), **meta)
    if model == MODEL_RATE_INDEPENDENT:
        band = d.get("force_band")
        return TurningPointNetwork(
            nets["network"], d.get("reversal_tolerance", 0.0), **meta, force_band=None if band is None else ForceBand.from_dict(band)
        )
    if "k0" not in d:
        raise ExleafError("nn-recurrent file misses k0")
    return RecurrentNetworkPair(nets["loading"], nets["unloading"], d["k0"], d.get("sample_interval"), **meta)


def save_network(law: NetworkLaw, path) -> None:
    """Write a network law to ``path``: ``.json`` (weights as lists) or ``.npz`` (arrays).

    Both are written atomically; ``.npz`` holds only float arrays and one JSON string, so it
    loads with ``allow_pickle=False``.
    """
    from ..io import atomic_write_text

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        atomic_write_text(path, json.dumps(law.to_dict(), indent=1) + "\n")
    elif suffix == ".npz":
        _write_npz(law, path)
    else:
        raise ExleafError(f"network files end in .json or .npz, got {path.name!r}")


def _write_npz(law: NetworkLaw, path: Path) -> None:
    import io as _io

    from ..io import atomic_write_bytes

    d = law.to_dict()
    arrays = {}
    for name, entry in d["networks"].items():
        arrays[f"theta_{name}"] = np.asarray(entry.pop("theta"), dtype=float)
    arrays["meta_json"] = np.array(json.dumps(d))
    buf = _io.BytesIO()
    np.savez(buf, **arrays)
    atomic_write_bytes(path, buf.getvalue())


def load_network(path) -> NetworkLaw:
    """Read a network law from a ``.json`` or ``.npz`` file (never unpickles)."""
    path = Path(path)
    if not path.is_file():
        raise ExleafError(f"network file not found: {path}")
    if path.suffix.lower() == ".npz":
        try:
            with np.load(path, allow_pickle=False) as z:
                d = json.loads(str(z["meta_json"]))
                thetas = {k[len("theta_") :]: z[k] for k in z.files if k.startswith("theta_")}
        except (OSError, ValueError, KeyError) as e:
            raise ExleafError(f"cannot read network file {path}: {e}") from None
        return network_from_dict(d, thetas)
    try:
        d = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise ExleafError(f"broken JSON in {path}: {e.msg} at line {e.lineno}") from None
    except OSError as e:
        raise ExleafError(f"cannot read network file {path}: {e.strerror}") from None
    return network_from_dict(d)
