"""Reusable njit building blocks for contact-law authors (shear springs, mixing rules).

Plugins may call these from their own njit functions; numba inlines them into the kernel.
"""
