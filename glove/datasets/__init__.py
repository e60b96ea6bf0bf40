"""Public glove data sets shipped with the package (UC2017 SG24, users 1-6; MIT, see LICENSE)."""

from glove.datasets.uc2017 import UC2017Data, load_uc2017

__all__ = ["UC2017Data", "load_uc2017"]
