"""Mode post-processing: classes by kinetic energy (docs/modal.md)."""
