"""Config checks (``checks:``) and measured-quantity names, checked before a run.

A check's ``expected`` expression is evaluated only after the run, when the derived values
(masses, dt, ...) are known; a typo in it (an unknown name, a missing key, a disallowed
construct) would then surface only after hours of simulation. So at validation the
expression is evaluated once with the config's values and placeholder derived values (1.0
for each particle's mass, inertia and radius, and for dt, duration, ...): an ExpressionError
is a config error; arithmetic that fails on the placeholders is left for the real evaluation.

A measured name (``checks[].measured``, a sweep's ``outputs``) must start with a prefix some
part of the run measures: ``run.``, ``final.``, or a diagnostic's prefix (its ``name``
parameter, else its kind; see ``Diagnostic.measured_prefix``).
"""
from __future__ import annotations

from granflow.config.expressions import ExpressionError, evaluate

# the derived values a check expression may use (granflow.experiment.derived_values)
PER_PARTICLE = ("mass", "inertia", "radius")
SCALARS = ("dt", "n_steps", "duration", "t_crit", "time")
ALWAYS_MEASURED = ("run", "final")


class _EveryIndex:
    """Stands in for a per-particle list whose length is known only once the particles are
    generated or packed: every index gives the placeholder."""

    def __getitem__(self, key):
        if isinstance(key, int):
            return 1.0
        raise TypeError("list indices must be integers")


def placeholder_names(cfg) -> dict:
    """The names a check expression sees, with placeholder derived values."""
    names = dict(cfg.as_written().model_dump(mode="json"))
    per = [1.0] * len(cfg.particles) if cfg.particles else _EveryIndex()
    names["derived"] = {**{k: per for k in PER_PARTICLE}, **{k: 1.0 for k in SCALARS}}
    return names


def measured_prefixes(cfg, registry) -> list[str] | None:
    """The prefixes of the quantities a run of ``cfg`` measures; None when a diagnostic does
    not declare its prefix (its names cannot be checked)."""
    out = list(ALWAYS_MEASURED)
    for d in cfg.diagnostics:
        prefix = registry.get("diagnostic", d.kind).measured_prefix(d)
        if prefix is None:
            return None
        out.append(prefix)
    return out


def measured_name_problem(name: str, prefixes: list[str] | None) -> str | None:
    """Why ``name`` cannot be a measured quantity of the run (None: it may be)."""
    if prefixes is None or name.split(".", 1)[0] in prefixes:
        return None
    from granflow.config.schema import did_you_mean

    return (f"'{name}' is measured by nothing in this run{did_you_mean(name.split('.')[0], prefixes)}"
            f"; measured names start with {', '.join(p + '.' for p in prefixes)} (run., final.: "
            "always; the others: the run's diagnostics)")


def check_problems(cfg, registry) -> list[str]:
    """Problems of ``checks:`` found before the run: unusable expected expressions and measured
    names nothing in the run measures."""
    if not cfg.checks:
        return []
    problems = []
    names = placeholder_names(cfg)
    prefixes = measured_prefixes(cfg, registry)
    for k, c in enumerate(cfg.checks):
        why = measured_name_problem(c.measured, prefixes)
        if why:
            problems.append(f"checks.{k}.measured: {why}")
        try:
            evaluate(c.expected, names)
        except ExpressionError as exc:
            problems.append(f"checks.{k}.expected: {exc}")
        except (ArithmeticError, TypeError, ValueError, KeyError, IndexError):
            pass  # arithmetic on the placeholder values; the real values decide after the run
    return problems
