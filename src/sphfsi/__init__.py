"""sphfsi: SPH fluid, SPH shells and pinball contact for fast transient fluid-structure interaction."""

__version__ = "0.1.0"
