"""Damping-slot contact sub-models: normal dashpots and the tangential dashpot they propose."""
