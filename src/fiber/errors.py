"""Exceptions raised by the simulator, each naming what went wrong and where."""

from __future__ import annotations

from pydantic import ValidationError


class ParameterError(ValueError):
    """Invalid input: a parameter, protocol or desmin field outside what is allowed."""

    @classmethod
    def from_pydantic(cls, exc: ValidationError, what: str) -> ParameterError:
        lines = []
        for err in exc.errors():
            field = ".".join(str(p) for p in err["loc"]) or "(model)"
            got = err.get("input")
            msg = err["msg"]
            if err["type"] == "extra_forbidden":
                msg = "unknown field"
            lines.append(f"{what} '{field}': {msg} (got {got!r})")
        return cls("; ".join(lines))


class SimulationError(RuntimeError):
    """The integration left the physical range (NaN, inf or a non-physical length) or could not
    continue (the step-size control of the default integrator fell below its minimum step)."""

    def __init__(self, message: str, time_s: float, row: int | None = None,
                 column: int | None = None):
        where = "" if row is None else f", row {row}, column {column}"
        super().__init__(f"{message} at t = {time_s:.6g} s{where}")
        self.problem = message
        self.time_s = time_s
        self.row = row
        self.column = column


class StepSizeWarning(UserWarning):
    """The default integrator's steps collapsed far below what plausible values need: the run
    goes on, and may take hours (N-4)."""
