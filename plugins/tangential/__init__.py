"""Tangential-slot contact sub-models: shear springs with a Coulomb limit."""
