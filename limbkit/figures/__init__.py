"""Figures of the notebooks: one function per figure, taking data and returning a matplotlib Figure."""
