"""Deliberately broken plugins: each one must fail the conformance suite with a message that
names the law it breaks (tests/test_conformance_broken.py)."""
