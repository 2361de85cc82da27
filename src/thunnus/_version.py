"""The package's version: the one definition, read by ``pyproject.toml`` at build time
(``[tool.setuptools.dynamic]``) and by ``thunnus --version``, the output manifests and the sweeps'
plan hash at run time (reading it from the installed metadata instead costs a fresh process about
0.15 s of imports)."""

__version__ = "0.1.0"
