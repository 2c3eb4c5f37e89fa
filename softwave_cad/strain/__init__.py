"""Limited-strain layers: strips of exact face length, nesting on sheets, DXF cut files."""
