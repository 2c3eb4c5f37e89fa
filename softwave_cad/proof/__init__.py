"""Read-back proofs of written solid files (trimesh for STL/3MF, a fresh OCC import for STEP)."""
