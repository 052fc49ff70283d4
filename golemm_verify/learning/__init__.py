"""Tabular learners and the paper's experiments (Section 4: Figures 3a, 3b and 4)."""
