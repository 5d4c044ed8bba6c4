"""What-if simulations from a filmed jump or a template: variations, sweeps, optimisation, comparison.

Pure numerics on top of :mod:`sim.simulation` (no web, database or files).  ``variations`` names and
bounds what a coach may change, ``baseline`` builds the initial state and joint drive from an
analysis (or a template), ``apply`` turns variations into a changed state and drive, ``sweep`` and
``optimise`` run many variants, ``compare`` lays results side by side.
"""
