"""postflight: reproducible post-flight analysis of launcher bending-mode telemetry."""

__version__ = "0.1.0"
__all__ = ["__version__"]
