"""Analyses of a jump: requests, the stored results and their plots."""
