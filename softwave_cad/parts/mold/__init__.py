"""The PLA casting mold, by job: plan (dimensions), solids (description nodes), placement
(print transforms) and checks."""
