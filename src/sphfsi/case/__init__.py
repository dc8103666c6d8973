"""Case files: units, the TOML schema, loading with overrides, and the initial particles they describe."""
