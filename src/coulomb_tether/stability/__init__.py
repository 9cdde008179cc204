"""Stability analysis: characteristic polynomials, Routh-Hurwitz, root loci."""
