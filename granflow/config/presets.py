"""The short form ``contact_model: {kind: ...}`` as a preset of slots (issue #12).

``slots_from_whole_law(raw)`` turns a raw (merged, not yet validated) 2D config that gives its
law as a whole-law ``contact_model`` plus a ``damping`` list into the equivalent config for the
slot engine (``contact: {normal, damping, tangential, rolling, fn_crit, lever_arm,
friction_rule}``): the same law, so ``SlotSimulation(validate(slots_from_whole_law(raw)))``
reproduces ``Simulation(validate(raw))`` to round-off (``tests/slots/test_presets.py``).

Only exact translations are made. A law or an option that the slots cannot reproduce exactly
raises a ``ValueError`` that names it, its value and why; so does a contact model that is not
one of granflow's built-in whole laws. The mapping table and the gaps: docs/slot-engine.md,
"The short form as a preset". Conventions (PFC: Coulomb limit on the spring force, the shear
dashpot off while sliding, full-radius lever arms): docs/physics.md.

``granflow.config.validate`` applies the translation to every short-form config it can
translate exactly and refuses a third-party whole law (``ThirdPartyWholeLaw``) and a built-in
one with an option the slots cannot reproduce (``NoSlotEquivalent``); the other untranslated
cases (a third-party contact-scope damping) are refused by ``validate`` (no engine runs them).
"""
from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from granflow_plugins.contact.hertz import HertzParams
from granflow_plugins.contact.hooke import HookeParams
from granflow_plugins.contact.hysteretic import HystereticParams
from granflow_plugins.contact.luding import LudingParams
from granflow_plugins.damping.mass_viscous import MassViscousParams
from granflow_plugins.damping.viscous import ViscousParams
from pydantic import BaseModel

# whole-law material key -> slot material key (the shear spring moved to linear_history)
MATERIAL_RENAMES = {"ks": "kt"}
# the whole-law contact-scope dampings with a damping-slot equivalent
CONTACT_DAMPINGS = {"viscous": ViscousParams, "mass_viscous": MassViscousParams}
# particle-scope dampings of granflow (kept in `damping:`); others are asked of the registry
PARTICLE_DAMPINGS = frozenset({"local"})



class NoSlotEquivalent(ValueError):
    """A built-in whole law with an option the slots cannot reproduce exactly: no engine runs
    it, so ``granflow.config.validate`` refuses the config (the message names the option,
    its value, why, and what to write instead)."""


def no_slot_equivalent(option: str, value: Any, why: str, instead: str) -> NoSlotEquivalent:
    """The error for an option the slots cannot reproduce exactly."""
    return NoSlotEquivalent(f"{option}: {value!r} has no slot equivalent ({why}), and no engine "
                            f"runs a whole law any more; {instead}")


def port_advice() -> str:
    """How to port a whole-law contact model (a ``ContactModel`` plugin) to sub-model slots:
    the sentence the config preset and the conformance suite both give."""
    from granflow.abi import ABI_VERSION

    return ("Port it to sub-model slots: a granflow.plugin_api.SubModel with slot = 'normal' "
            "(or a composite of slots), abi_version = the granflow.abi.ABI_VERSION it is written "
            f"against ({ABI_VERSION}) and a kernel(g, c, h, out), published by a "
            "granflow_submodels hook (`granflow new-plugin NAME --slot normal` writes a "
            "skeleton; docs/writing-a-contact-model.md, 'Porting a whole-law contact model'), "
            "then give the law as `contact: {normal: {kind: ...}, tangential: {kind: "
            "linear_history}}`")


def is_builtin_whole_law(cls: type) -> bool:
    """Whether a ``contact_model`` plugin class is one of granflow's own whole laws, the ones
    the short form translates into slots (``LAWS``); any other cannot run (no engine runs a
    whole law)."""
    return getattr(cls, "name", None) in LAWS and (
        getattr(cls, "__module__", "") or "").startswith("granflow_plugins.")


class ThirdPartyWholeLaw(ValueError):
    """A ``contact_model`` kind that is not one of granflow's built-in whole laws: only those
    translate into slots, and no engine runs a whole law (the whole-law engine is retired), so
    ``granflow.config.validate`` refuses such a config; the message says how to port the law."""

    def __init__(self, kind: Any):
        super().__init__(
            f"contact_model.kind: {kind!r} is not a built-in whole law (the short form "
            f"translates {', '.join(sorted(LAWS))} into sub-model slots); a third-party "
            "whole-law contact model (a ContactModel plugin) cannot run: the whole-law engine "
            f"is retired. {port_advice()}")


@dataclass(frozen=True)
class _Law:
    """How one built-in whole law maps onto slots."""

    Params: type[BaseModel]
    normal_options: tuple[str, ...]  # law options that become the normal slot's parameters
    # the normal slot sets F_n,crit itself (Luding: the force above the adhesive limit)
    normal_sets_fn_crit: bool
    # whether the normal force may pull with these options (then max(F, 0) != |F| may happen)
    may_pull: Callable[[BaseModel], bool]


LAWS: dict[str, _Law] = {
    "hooke": _Law(HookeParams, (), False, lambda p: False),
    "hysteretic": _Law(HystereticParams, ("notension",), False,
                       lambda p: not p.notension),
    "luding": _Law(LudingParams, ("f0", "phi_f"), True, lambda p: True),
    # PFC's simplified Hertz-Mindlin: its own normal and tangential slots (hertz_pfc)
    "hertz": _Law(HertzParams, ("wall_properties",), False, lambda p: False),
}


def slots_from_whole_law(raw: dict) -> dict:
    """The raw config ``raw`` (2D, ``contact_model`` + ``damping``) with its law as slots.

    Returns a new dict (``raw`` is not changed): ``contact_model`` replaced by ``contact``,
    the materials' ``ks`` renamed ``kt``, the contact-scope dampings (``viscous``,
    ``mass_viscous``; several become one ``dashpots`` slot) moved into the ``damping`` slot,
    particle-scope dampings left in ``damping:``, and with ``integration.dt: auto`` each
    material's particle stiffness written into ``integration.particle_stiffness``, so the
    slot engine finds the whole-law engine's dt (PFC's t_crit) and both engines step alike.
    Raises ``ValueError`` for what has no exact slot equivalent (``ThirdPartyWholeLaw`` for a
    contact model that is not a built-in whole law).
    """
    if not isinstance(raw, dict):
        raise ValueError(f"a config must be a mapping (got {type(raw).__name__})")
    out = copy.deepcopy(raw)
    if "contact" in out:
        raise ValueError("contact: the config already gives its law as slots; the preset "
                         "translates a whole-law contact_model only")
    if "contact_model" not in out:
        raise ValueError("contact_model: missing; the preset translates a whole-law "
                         "contact_model into slots")
    if out.get("dimension", 2) != 2:
        raise ValueError(f"dimension: {out['dimension']!r}; a whole-law contact_model is 2D only")
    cm = out.pop("contact_model")
    if not isinstance(cm, dict):
        raise ValueError(f"contact_model: must be a mapping with a kind (got {cm!r})")
    kind = cm.get("kind")
    if kind not in LAWS:
        raise ThirdPartyWholeLaw(kind)
    law = LAWS[kind]
    params = law.Params.model_validate(cm)
    dashpots, particle = _split_damping(out.get("damping", []))
    tangential_dashpot = any(_tangential_rate(k, p) > 0.0 for k, p in dashpots)
    normal_dashpot = any(_normal_rate(k, p) > 0.0 for k, p in dashpots)
    # the whole law limits the spring alone; shear_dashpot_while_sliding keeps its dashpot on
    cap = ("spring_keep_dashpot" if params.shear_dashpot_while_sliding and tangential_dashpot
           else "spring")
    fn_crit = "elastic"
    if params.coulomb_with_dashpot and normal_dashpot:
        if law.normal_sets_fn_crit:
            # the whole law limits friction by max(f_hys + kc delta + F_d, 0); the slot
            # engine adds the dashpot only to a limit it computes itself (contact.fn_crit),
            # never to one a normal slot sets, and no damping slot adds it
            raise no_slot_equivalent(
                "contact_model.coulomb_with_dashpot", True,
                f"the {kind} normal slot sets the Coulomb limit's normal force itself, the "
                "force above the adhesive limit without the dashpot",
                "drop coulomb_with_dashpot (the Coulomb limit of the force above the adhesive "
                "limit, without the dashpot) or the normal dashpot, or give the law as slots "
                "(`contact: {normal: {kind: luding}, damping: {...}, tangential: {kind: "
                "linear_history}}`)")
        # the whole law limits friction by max(F_n + F_d, 0); where the total cannot pull
        # (a law without tension, a notension dashpot) that is |F_n + F_d| (fn_crit: total)
        pulls = law.may_pull(params) or not all(p.notension for _, p in dashpots)
        fn_crit = "total_positive" if pulls else "total"

    normal_kind = "hertz_pfc" if kind == "hertz" else kind
    contact: dict[str, Any] = {
        "normal": {"kind": normal_kind, **{k: getattr(params, k) for k in law.normal_options
                                           if getattr(params, k) is not None}},
    }
    if dashpots:
        contact["damping"] = _damping_slot(dashpots)
    if kind == "hertz":
        contact["tangential"] = {"kind": "hertz_pfc", "cap": cap,
                                 "wall_properties": params.wall_properties,
                                 "shear_force_scaling": params.shear_force_scaling}
    else:
        contact["tangential"] = {"kind": "linear_history", "cap": cap}
    if params.rolling_friction > 0.0:
        contact["rolling"] = {"kind": "epsd", "mu_r": params.rolling_friction}
    contact.update(fn_crit=fn_crit, lever_arm="radius", friction_rule=params.friction_rule)

    integration = out.get("integration")
    if isinstance(integration, dict) and integration.get("dt", "auto") == "auto":
        out["integration"] = {**integration, "particle_stiffness": particle_stiffness(raw)}
    out["contact"] = contact
    out["damping"] = particle
    out["materials"] = _renamed_materials(out.get("materials", {}))
    return out


def particle_stiffness(raw: dict) -> dict[str, float]:
    """Each material's particle stiffness (N/m) under the config's whole law
    (``ContactModel.particle_stiffness``): what PFC's t_crit = min over particles of
    sqrt(m / k) reads. The preset writes it into ``integration.particle_stiffness``, so the
    slot engine resolves ``dt: auto`` as the whole-law engine did, once the particles exist
    (listed, generated or from ``start_from``; ``granflow.engine.timestep``)."""
    from granflow.config.schema import config_model
    from granflow.plugin_api.registry import get_registry

    # the schema alone (no preset, no loader: the loader calls this module)
    cfg = config_model().model_validate(copy.deepcopy(raw))
    law = get_registry().get("contact_model", cfg.contact_model.kind)
    return {n: float(law.particle_stiffness(law.MaterialParams.model_validate(
        m.model_extra or {}))) for n, m in cfg.materials.items()}


def _split_damping(entries) -> tuple[list[tuple[str, BaseModel]], list]:
    """(kind, params) of each contact-scope damping, in order, and the particle-scope
    entries, unchanged."""
    if not isinstance(entries, list):
        raise ValueError(f"damping: must be a list (got {entries!r})")
    contact: list[tuple[str, BaseModel]] = []
    particle: list = []
    for k, d in enumerate(entries):
        kind = d.get("kind") if isinstance(d, dict) else None
        if kind in CONTACT_DAMPINGS:
            contact.append((kind, CONTACT_DAMPINGS[kind].model_validate(d)))
        elif kind in PARTICLE_DAMPINGS or _scope(kind) != "contact":
            particle.append(d)  # unknown kinds too: validation names them
        else:
            raise ValueError(f"damping.{k}.kind: {kind!r} is a third-party contact-scope "
                             "damping with no slot equivalent; give the law as slots "
                             "(`contact:`) with a damping sub-model")
    return contact, particle


def _scope(kind) -> str | None:
    """A damping plugin's scope ('contact' or 'particle'), None if no plugin has that name."""
    from granflow.plugin_api.registry import get_registry

    reg = get_registry()
    cls = reg.plugins.get("damping", {}).get(kind) if isinstance(kind, str) else None
    return None if cls is None else cls.scope


def _damping_slot(dashpots: list[tuple[str, BaseModel]]) -> dict:
    """The damping slot of the contact-scope dampings: one as itself, several as
    ``dashpots`` (summed in their order, as the whole-law engine sums them)."""
    if len(dashpots) > 1:
        return {"kind": "dashpots", "terms": [
            {"kind": kind, "normal": _normal_rate(kind, p),
             "tangential": _tangential_rate(kind, p), "notension": p.notension}
            for kind, p in dashpots]}
    kind, p = dashpots[0]
    if kind == "viscous":
        return {"kind": "viscous", "beta_n": p.beta_n, "beta_t": p.beta_s,
                "notension": p.notension}
    return {"kind": "mass_viscous", "gamma_n": p.gamma_n, "gamma_t": p.gamma_t,
            "notension": p.notension}


def _normal_rate(kind: str, p: BaseModel) -> float:
    return p.beta_n if kind == "viscous" else p.gamma_n


def _tangential_rate(kind: str, p: BaseModel) -> float:
    return p.beta_s if kind == "viscous" else p.gamma_t


def _renamed_materials(materials) -> dict:
    if not isinstance(materials, dict):
        return materials  # validation reports it
    out = {}
    for name, m in materials.items():
        if not isinstance(m, dict):
            out[name] = m
            continue
        clash = [new for old, new in MATERIAL_RENAMES.items() if old in m and new in m]
        if clash:
            raise ValueError(f"materials.{name}: gives both ks and kt; the whole-law laws "
                             "read ks (the preset renames it kt)")
        out[name] = {MATERIAL_RENAMES.get(k, k): v for k, v in m.items()}
    return out

