"""Writers of solid files: binary STL, 3MF (named objects with transforms), STEP (AP214)."""
