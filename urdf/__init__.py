"""Model files shipped as the package data `biped_drake.urdf` (see pyproject.toml)."""
