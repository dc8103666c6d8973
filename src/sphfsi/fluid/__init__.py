"""Weakly compressible SPH fluid (paper section 2.2; method.md section 4)."""
