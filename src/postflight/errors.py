"""Error types, one per failure family; messages name the file, offset or key and what was expected."""

__all__ = [
    "PostflightError",
    "ConfigError",
    "MissionError",
    "SoundingError",
    "TelemetryError",
    "Level1Error",
    "ArchiveError",
]


class PostflightError(Exception):
    """Base of every user-facing postflight error (the CLI prints it as one line)."""


class ConfigError(PostflightError, ValueError):
    """A configuration or scenario file is invalid (names the file and key)."""


class MissionError(ConfigError):
    """A mission file or one of its data files is invalid."""


class SoundingError(PostflightError, ValueError):
    """A sounding file cannot be read (names the file and line)."""


class TelemetryError(PostflightError, ValueError):
    """A telemetry directory or frame stream is not valid PFTM-1 (names the file and byte offset)."""


class Level1Error(PostflightError, ValueError):
    """A level-1 NetCDF file does not follow docs/level1.md."""


class ArchiveError(PostflightError, ValueError):
    """An archive is malformed or fails verification."""
