"""Uncertainty quantification of the ride index: gPC and Monte Carlo (built in a later issue).

Every run goes through :func:`ridegym.simulate`'s batched simulator, whose
``params`` argument takes one array per uncertain parameter.
"""
