"""Utilities every layer may use, at the bottom of the stack: the BLAS thread limit of the
fits (:mod:`.blas`), the progress reports of long jobs (:mod:`.progress`) and the argument
checks of orders, bands, exponents, frequency and time grids (:mod:`.checks`)."""
