"""Foundation layer: the error family, the result type of checks and proofs, and the tolerance
record. It imports nothing else of the package; every other layer may import it."""
