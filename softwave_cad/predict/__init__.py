"""Prediction of the wave a discrete, fabricable layout really makes (pure numpy)."""
