"""Frequency-response result of an exact system: :class:`FrequencyResponse`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FrequencyResponse"]


@dataclass(frozen=True)
class FrequencyResponse:
    """Frequency response of a system on ``s = j omega``.

    Attributes
    ----------
    omega : ndarray
        Angular frequencies (rad/s).
    response : ndarray
        Complex values ``H(j omega)``.

    Unpacks as ``magnitude, phase, omega`` like python-control's
    ``FrequencyResponseData``, but **phase is in degrees** (unwrapped).
    """

    omega: np.ndarray
    response: np.ndarray

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.response)

    @property
    def magnitude_db(self) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(np.abs(self.response))

    @property
    def phase(self) -> np.ndarray:
        """Unwrapped phase in degrees (continuous along increasing omega)."""
        return np.degrees(np.unwrap(np.angle(self.response)))

    def __iter__(self):
        return iter((self.magnitude, self.phase, self.omega))
