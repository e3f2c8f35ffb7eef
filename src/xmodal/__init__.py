"""xmodal: visual-to-haptic-audio cross-modal transfer learning of hidden object characteristics."""

__version__ = "0.1.0"
