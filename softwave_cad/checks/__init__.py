"""Design checks: each names itself, its figure and its bound."""
