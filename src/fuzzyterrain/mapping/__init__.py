"""One scan to one map: the fuzzy elevation map value, its reliability mask, the metrics and the
pipeline that builds them (sub-sample → fit ``H`` → fit ``V`` → evaluate).

Layer: above ``scan``, ``subsample`` and ``fuzzy``; below ``baselines``, ``evaluation``,
``export`` and ``cli``.
"""
