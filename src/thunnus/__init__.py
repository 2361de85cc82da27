"""thunnus: compliant-body robotic fish, modelled, simulated and measured."""

from thunnus._version import __version__

__all__ = ["__version__"]
