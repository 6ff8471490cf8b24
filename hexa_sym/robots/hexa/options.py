"""Model options (docs/decisions.md): which IK branch, which arm planes, which inertia frame."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


from hexa_sym.validators import check_n_threads  # noqa: F401  (its former home)
from hexa_sym.errors import InvalidOptionError

Branch = Literal["out", "in"]
ArmPlanes = Literal["pair", "radial"]
InertiaFrame = Literal["RIRt", "RtIR"]

_BRANCH_ALIASES = {"out": "out", "elbow-out": "out", "-1": "out", "in": "in", "elbow-in": "in", "+1": "in", "1": "in"}


@dataclass(frozen=True)
class ModelOptions:
    """Modelling choices; the defaults are the ones that reproduce the paper's Table 2.

    Parameters
    ----------
    branch : {"out", "in"}
        IK branch: "out" is s = -1 of docs/robots/hexa.md#inverse-kinematics (elbow out, the working branch for z > 0),
        "in" is s = +1 (the "+" sign printed in eq. 13).
    arm_planes : {"pair", "radial"}
        "pair": both arms of a pair swing in parallel planes normal to the shared motor axis
        (docs/decisions.md#arm-planes);
        "radial": the literal reading of eq. 10, arm i in the radial plane through θ_Bi.
    inertia_frame : {"RIRt", "RtIR"}
        World-frame platform inertia R I Rᵀ (correct) or the paper's printed Rᵀ I R.
    """

    branch: Branch = "out"
    arm_planes: ArmPlanes = "pair"
    inertia_frame: InertiaFrame = "RIRt"

    def __post_init__(self) -> None:
        b = None if isinstance(self.branch, bool) else _BRANCH_ALIASES.get(str(self.branch).strip().lower())
        if b is None:
            raise InvalidOptionError(f"branch must be 'out' (s=-1, default) or 'in' (s=+1), got {self.branch!r}")
        object.__setattr__(self, "branch", b)
        if self.arm_planes not in ("pair", "radial"):
            raise InvalidOptionError(f"arm_planes must be 'pair' or 'radial', got {self.arm_planes!r}")
        if self.inertia_frame not in ("RIRt", "RtIR"):
            raise InvalidOptionError(f"inertia_frame must be 'RIRt' or 'RtIR', got {self.inertia_frame!r}")

    @property
    def sign(self) -> int:
        """The sign s of eq. 13."""
        return -1 if self.branch == "out" else 1

    def key(self) -> str:
        return f"{self.branch}-{self.arm_planes}-{self.inertia_frame}"


#: The model options ModelOptions accepts.
OPTION_NAMES: tuple[str, ...] = ("branch", "arm_planes", "inertia_frame")


def _check_names(names, where: str) -> None:
    unknown = [k for k in names if k not in OPTION_NAMES]
    if unknown:
        raise InvalidOptionError(
            f"unknown model option{'s' if len(unknown) > 1 else ''} {', '.join(repr(k) for k in unknown)} in "
            f"{where}; valid options are {', '.join(OPTION_NAMES)}")


def as_options(options=None, **kwargs) -> ModelOptions:
    """Model options from a :class:`ModelOptions`, a dict, or keyword arguments (which override).

    Raises
    ------
    InvalidOptionError
        (a ``ValueError``) for an unknown option name (listing the valid ones) or value.
    """
    _check_names(kwargs, "the keyword arguments")
    if options is None:
        return ModelOptions(**kwargs)
    if isinstance(options, ModelOptions):
        if kwargs:
            from dataclasses import replace
            return replace(options, **kwargs)
        return options
    if isinstance(options, dict):
        _check_names(options, "options")
        return ModelOptions(**{**options, **kwargs})
    raise InvalidOptionError(f"options must be a ModelOptions or a dict, got {type(options).__name__}")
