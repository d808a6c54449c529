"""Twisting-resistance slot sub-models (torque about the contact normal; 3D)."""
