"""Laws written in Python that the tests share, each computing what an engine law computes, in
the same order."""

COARSE = {"dt": 1e-2}
"""A coarse step keeps runs of a law calling Python short."""


class PD:
    """The paper's PD (3), written as the built-in law computes it."""

    states = 0

    def __init__(self, k1=1.0, k2=1.25):
        self.k1, self.k2 = k1, k2

    def evaluate(self, tau, xc, y):
        return -self.k1 * y[0] - self.k2 * y[1], ()


class FilteredPD:
    """A PD whose velocity passes a first-order lag: xc' = -5 xc + 5 q2, u = -q1 - 1.2 xc,
    in the order the state-space law computes it."""

    states = 1

    def evaluate(self, tau, xc, y):
        u = -1.0 * y[0] + 0.0 * y[1] + -1.2 * xc[0]
        rate = 0.0 * y[0] + 5.0 * y[1] + -5.0 * xc[0]
        return u, (rate,)
