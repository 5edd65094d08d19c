"""CBL, the Control Basis Language."""

__version__ = "0.1.0"
