"""thunnus: compliant-body robotic fish, modelled, simulated and measured."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("thunnus")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without installing
    __version__ = "0+unknown"
