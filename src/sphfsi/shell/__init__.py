"""SPH shell (SPHS): Mindlin-Reissner shells with MLS approximation on nodes and stress points
(method.md section 5)."""
