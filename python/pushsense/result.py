"""The one shape every result shares, in the manner of
`scipy.integrate.solve_ivp`: `status` (an int whose codes each result
documents; 0 is the plain success), `success` (a bool) and `message` (why)."""

from __future__ import annotations


class Result:
    """Base of `Trajectory`, `SenseResult`, `Candidates` and `ObserveResult`.

    Subclasses set `status` and `message`; `success` is `status >= 0` unless
    a subclass says otherwise (a locate or observe result succeeds only with
    status 0).
    """

    status: int
    message: str

    @property
    def success(self) -> bool:
        return self.status >= 0

    def summary(self) -> str:
        """One line for a log or the command's stderr."""
        return f"{type(self).__name__}: status {self.status} ({'ok' if self.success else 'failed'}): {self.message}"


__all__ = ["Result"]
