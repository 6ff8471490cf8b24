"""hexa_sym: symbolic model, generated-C evaluator and design optimisation of the 6-RUS Hexa robot."""
from .design import Design, DESIGN_VARIABLES, BOUNDS_LOWER, BOUNDS_UPPER
from .errors import (HexaError, InvalidDesignError, InvalidPoseError, InvalidOptionError,
                     CompilerUnavailableError)

__version__ = "0.1.0"
from .options import ModelOptions
from .workspace import Grid, make_grid
from .indices import local_indices, global_indices, LocalIndices, GlobalIndices
