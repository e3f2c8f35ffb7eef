"""Phase 1 (vision VAE) and phase 2 (haptic-audio encoder + LSTM) networks."""
