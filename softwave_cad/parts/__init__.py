"""Kernel-neutral part descriptions: one description, built by either kernel."""
