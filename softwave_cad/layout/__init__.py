"""Discrete channel layouts: the paper's rule and the fabricable window rule."""
