"""Exact engine of the one-orbit aphelion map (subpackage by concept)."""
