"""
Conversion of numpy results to plain JSON types (shared by the CLI and the linear models).

Pure Python and numpy: no ROS, no import of the rest of the package.
"""

import math

import numpy as np


def to_jsonable(obj):
    """
    Convert numpy scalars/arrays (and nested containers) to plain JSON types.

    Dict keys become strings, tuples and arrays lists, and non-finite floats None.

    Parameters
    ----------
    obj : object
        A dict, list, tuple, ndarray or scalar, nested in any way.

    Returns
    -------
    object
        The same data as dict, list, bool, int, float, None (or other values unchanged).

    """
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj
