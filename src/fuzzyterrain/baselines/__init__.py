"""Baselines of the paper: grid-max + first-order Gaussian ANFIS [23], QSlim mesh."""
