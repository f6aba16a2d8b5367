"""Joint paths: following an object's or a hand's prescribed path with IK, checking a path, the results."""
