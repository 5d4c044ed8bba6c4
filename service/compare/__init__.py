"""Comparisons of jumps and simulations: GET /api/v1/compare."""
