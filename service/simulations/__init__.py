"""What-if simulations: POST /api/v1/simulations, GET /api/v1/simulations/{id} and its pictures."""
