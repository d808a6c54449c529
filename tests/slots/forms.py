"""Config forms shared by the slot tests."""
from __future__ import annotations

import copy


def as_slots(raw: dict) -> dict:
    """The same experiment with the law given as slots (hooke + viscous, PFC conventions: the
    whole-law engine's Hooke law, which the preset also writes)."""
    raw = copy.deepcopy(raw)
    raw.pop("contact_model")
    (dash,) = raw.pop("damping")
    for m in raw["materials"].values():
        m["kt"] = m.pop("ks")
    raw["contact"] = {
        "normal": {"kind": "hooke"},
        "damping": {"kind": "viscous", "beta_n": dash["beta_n"], "beta_t": dash.get("beta_s", 0.0)},
        "tangential": {"kind": "linear_history", "cap": "spring"},
        "fn_crit": "elastic", "lever_arm": "radius"}
    raw["diagnostics"] = []
    return raw
