"""Ship physics: numpy/scipy/numba only, no web imports. Entry points are in ``simulate.py``."""
