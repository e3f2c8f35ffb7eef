"""The physics-simulated twin of the paper's box-swinging experiment (MuJoCo)."""
