"""Rolling-resistance slot sub-models (torques about the contact-plane axes)."""
