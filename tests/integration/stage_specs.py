"""A campaign run spec for the integration tests, as the campaign runner hands it to a stage."""

from exleaf.experiments import layouts, load_record


def stage_spec(stage, options, spring, layout, signal, params, **extra):
    """A campaign run spec as the runner hands it to a stage (inputs filled in)."""
    df = load_record(f"{spring}_{layout}_{signal}")
    lay = layouts.load_layouts()[layout]
    return dict(
        {
            "stage": stage,
            "options": options,
            "spring": spring,
            "signal": signal,
            "layout": {"name": layout, "a": lay.a, "b": lay.b},
            "hangers": None,
            "model": {"name": params.model, "kind": "physics"},
            "parameters": {},
            "factors": {},
            "trace_points": 0,
            "inputs": {"record": {c: df[c].to_numpy() for c in ("time", "displacement", "force")}, "params": params.to_dict()},
        },
        **extra,
    )
