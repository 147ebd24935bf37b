"""The pieces of a PD loop that the example controllers share: the gains of a second-order
loop, and the rate of a sampled signal by a filtered finite difference (the bench's
`sensor` and `reference` topics carry no derivatives)."""


def pd_gains(loop):
    """(k_p, k_d) = (ω², 2 ζ ω) of a loop given as (ω [rad/s], ζ)."""
    omega, zeta = loop
    return omega * omega, 2.0 * zeta * omega


class RateEstimate:
    """d/dt of a sampled signal: a finite difference through a first-order low-pass of time
    constant `filter_s`."""

    def __init__(self, dt, filter_s):
        self.alpha = dt / (filter_s + dt)
        self.last = None
        self.rate = 0.0

    def update(self, value, dt):
        if self.last is not None:
            self.rate += self.alpha * ((value - self.last) / dt - self.rate)
        self.last = value
        return self.rate
