"""Applications on top of everything else: the command line, the robust-seat report, the paper's reproduction.

Nothing in ridegym, agents or uq imports this package (import-linter checks it).
"""
