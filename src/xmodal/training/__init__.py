"""Training loops for phase 1 and phase 2, with checkpoint/resume and early stopping."""
