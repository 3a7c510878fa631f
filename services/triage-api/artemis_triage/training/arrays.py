"""Array type aliases for the training code (numpy's own generic needs its type arguments)."""

from typing import Any

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[Any]  # mixed dtypes: labels, probabilities, feature matrices
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
