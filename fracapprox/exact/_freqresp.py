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
    delay : float
        Dead time ``tau`` of the system (0 without): the phase is that of the
        rational part, unwrapped, minus ``omega tau`` exactly (an unwrap of the whole
        phase would lose turns of ``exp(-j omega tau)`` between sparse frequencies).

    Unpacks as ``magnitude, phase, omega`` like python-control's
    ``FrequencyResponseData``, but **phase is in degrees** (unwrapped).
    """

    omega: np.ndarray
    response: np.ndarray
    delay: float = 0.0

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
        if not self.delay:
            return np.degrees(np.unwrap(np.angle(self.response)))
        rational = self.response * np.exp(1j * self.delay * self.omega)
        return np.degrees(np.unwrap(np.angle(rational)) - self.delay * self.omega)

    def __iter__(self):
        return iter((self.magnitude, self.phase, self.omega))
