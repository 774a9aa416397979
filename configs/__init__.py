"""Config files shipped as the package data `biped_drake.configs` (see pyproject.toml)."""
