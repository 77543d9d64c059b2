"""The Q-filter of the disturbance observer, Eq. (19), discretised by Tustin.

``Q(s) = a² / (s + a)²`` (unit DC gain, second order) is mapped to
discrete time with the bilinear transform ``s = (2/T)(z − 1)/(z + 1)``,
optionally pre-warped so the discrete −3 dB frequency equals the continuous
one. Each channel of a vector input is filtered independently (Q = q(s) I).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hic._validation import as_vector, check_count, check_positive
from hic.exceptions import InvalidGains

_HALF_POWER_RATIO = math.sqrt(math.sqrt(2.0) - 1.0)
"""ω_-3dB / a for a²/(s+a)²: |Q(jω)|² = 1/2 at ω = a √(√2 − 1)."""


def pole_from_cutoff(cutoff_hz: float) -> float:
    """Pole a [rad/s] of Eq. (19) whose −3 dB frequency is ``cutoff_hz``."""
    return 2.0 * math.pi * check_positive("cutoff_hz", cutoff_hz, InvalidGains) / _HALF_POWER_RATIO


def continuous_response(pole: float, frequency_hz: npt.ArrayLike) -> np.ndarray:
    """Complex response of Eq. (19), ``a²/(jω + a)²``, at ``frequency_hz`` [Hz]."""
    s = 2j * math.pi * np.asarray(frequency_hz, dtype=float)
    return pole**2 / (s + pole) ** 2


class QFilter:
    """Discrete second-order low-pass Q(z), Eq. (19), for vector signals.

    Args:
        cutoff_hz: −3 dB frequency [Hz], below the Nyquist frequency.
        sample_period: Sample period T [s].
        dimension: Number of channels.
        prewarp: Pre-warp so the discrete −3 dB frequency equals ``cutoff_hz``.

    Raises:
        InvalidGains: If the cutoff is not below the Nyquist frequency.
    """

    def __init__(
        self, cutoff_hz: float, sample_period: float, dimension: int, *, prewarp: bool = True
    ) -> None:
        cutoff = check_positive("cutoff_hz", cutoff_hz, InvalidGains)
        period = check_positive("sample_period", sample_period)
        nyquist = 0.5 / period
        if cutoff >= nyquist:
            raise InvalidGains(
                "cutoff_hz", f"a frequency below the Nyquist frequency {nyquist:g} Hz", f"{cutoff}"
            )
        # Pre-warping: the continuous prototype's −3 dB point is where Tustin
        # maps the desired discrete one, (2/T) tan(ω T / 2).
        prototype_hz = (
            math.tan(math.pi * cutoff * period) / (math.pi * period) if prewarp else cutoff
        )
        self.pole = pole_from_cutoff(prototype_hz)
        """Pole a of the continuous prototype [rad/s]."""
        self.cutoff_hz = cutoff
        self.sample_period = period
        self.dimension = check_count("dimension", dimension)
        k = 2.0 / period
        c = k + self.pole
        d = self.pole - k
        gain = (self.pole / c) ** 2
        self.numerator = np.array([gain, 2.0 * gain, gain])
        """b0, b1, b2 of Q(z) in powers of z⁻¹."""
        self.denominator = np.array([1.0, 2.0 * d / c, (d / c) ** 2])
        """1, a1, a2 of Q(z) in powers of z⁻¹."""
        self._z1 = np.zeros(self.dimension)
        self._z2 = np.zeros(self.dimension)

    def reset(self, value: npt.ArrayLike | None = None) -> None:
        """Reset the state to rest at the constant input ``value`` (zero if None)."""
        level = (
            np.zeros(self.dimension) if value is None else as_vector("value", value, self.dimension)
        )
        _, b1, b2 = self.numerator
        _, a1, a2 = self.denominator
        self._z2 = (b2 - a2) * level
        self._z1 = (b1 - a1) * level + self._z2

    def output(self, signal: np.ndarray) -> np.ndarray:
        """Output for the input ``signal`` without advancing the state.

        Q(z) of Eq. (19) in transposed direct form II: ``y = b0 u + z1``.
        Pair with :meth:`advance` to commit the sample.

        Args:
            signal: Input sample, shape (dimension,); not validated (hot path).

        Returns:
            Output sample, shape (dimension,).
        """
        return self.numerator[0] * signal + self._z1

    def advance(self, signal: np.ndarray, output: np.ndarray) -> None:
        """Commit one sample: update the state with its input and output."""
        _, b1, b2 = self.numerator
        _, a1, a2 = self.denominator
        self._z1 = b1 * signal - a1 * output + self._z2
        self._z2 = b2 * signal - a2 * output

    def step(self, signal: np.ndarray) -> np.ndarray:
        """Filter one sample of Eq. (19): :meth:`output` then :meth:`advance`.

        Args:
            signal: Input sample, shape (dimension,); not validated (hot path).

        Returns:
            Output sample, shape (dimension,).
        """
        output = self.output(signal)
        self.advance(signal, output)
        return output

    def frequency_response(self, frequency_hz: npt.ArrayLike) -> np.ndarray:
        """Complex response Q(e^{jωT}) at ``frequency_hz`` [Hz]."""
        z_inv = np.exp(-2j * math.pi * np.asarray(frequency_hz, dtype=float) * self.sample_period)
        b0, b1, b2 = self.numerator
        _, a1, a2 = self.denominator
        return (b0 + b1 * z_inv + b2 * z_inv**2) / (1.0 + a1 * z_inv + a2 * z_inv**2)


__all__ = ["QFilter", "continuous_response", "pole_from_cutoff"]
