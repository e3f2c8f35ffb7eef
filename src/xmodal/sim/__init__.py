"""The physics-simulated twin of the paper's box-swinging experiment (MuJoCo)."""

import os

# Offscreen rendering on the CPU (Mesa) unless the user chose another backend.
os.environ.setdefault("MUJOCO_GL", "egl")
