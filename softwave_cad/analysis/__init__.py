"""Identification of measured waves (TWR, U+, U-, D) and calibration of gamma."""
