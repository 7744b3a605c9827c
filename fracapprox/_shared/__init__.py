"""Utilities every layer may use, at the bottom of the stack: the BLAS thread limit of the
fits (:mod:`.blas`) and the progress reports of long jobs (:mod:`.progress`)."""
