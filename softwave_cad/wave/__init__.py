"""The paper's continuous wave model: pure numpy, no CAD import."""
