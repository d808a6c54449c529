"""PFC's critical time step, the rule ``dt: auto`` follows for a short-form config.

    t_crit = min over particles of sqrt(m_i / k_i)    (s)

with m_i the particle's mass (kg) and k_i its material's particle stiffness (N/m), as the
whole-law engine computed it (``ContactModel.particle_stiffness``). The short form's preset
(``granflow.config.presets``) writes each material's k into ``integration.particle_stiffness``,
so the slot engine finds the same dt once the particles exist (listed, generated or taken from
a checkpoint). Without it the slot engine uses its sub-models' time-step hints.
"""
from __future__ import annotations

import numpy as np


def pfc_critical_timestep(stiffness: dict[str, float], material_names: list[str],
                          particles) -> float:
    """t_crit (s) of the particles (``mass`` in kg and material index ``mat`` arrays) with the
    particle stiffness (N/m) of each material by name."""
    missing = [n for n in material_names if n not in stiffness]
    if missing:
        raise ValueError(f"integration.particle_stiffness: no stiffness for material(s) "
                         f"{', '.join(missing)}; give one (N/m) for each of "
                         f"{', '.join(material_names)}")
    if len(particles.mass) == 0:
        raise ValueError("integration.dt: 'auto' with particle_stiffness needs particles; "
                         "give dt in s")
    k = np.array([float(stiffness[n]) for n in material_names])
    return float(np.min(np.sqrt(particles.mass / k[particles.mat])))
