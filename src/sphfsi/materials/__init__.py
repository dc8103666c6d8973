"""Constitutive laws: one small module per law, scalar Numba functions called per integration point."""
