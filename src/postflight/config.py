"""Loading and validating YAML configuration, mission and scenario files against their JSON schemas."""

from __future__ import annotations

import copy
import json
from collections.abc import Mapping
from pathlib import Path

import yaml

from .errors import ConfigError

__all__ = ["SCHEMA_DIR", "load_yaml", "validate", "load_config", "validate_settings", "settings_from_json",
           "mission_analysis", "analysis_setting_names",
           "coerce_overrides"]

SCHEMA_DIR = Path(__file__).resolve().parents[2] / "workflow" / "schemas"
_PACKAGED = Path(__file__).resolve().parent / "schemas"


def _schema_path(name: str) -> Path:
    for d in (SCHEMA_DIR, _PACKAGED):
        p = d / f"{name}.schema.yaml"
        if p.is_file():
            return p
    raise FileNotFoundError(f"schema {name!r} not found in {SCHEMA_DIR}")


#: The safe loader, in libyaml's C implementation when PyYAML was built with it (the same mappings as
#: ``yaml.safe_load``, several times faster on the mission files every job reads).
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_yaml(path) -> dict:
    """Read a YAML mapping; a missing file or a syntax error is a one-line ConfigError.

    Parameters
    ----------
    path : path-like
        YAML file whose top level is a mapping.

    Returns
    -------
    dict
        The parsed mapping.

    Raises
    ------
    ConfigError
        The file cannot be read, is not valid YAML (the line is named) or is not a mapping.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ConfigError(f"{path}: cannot read ({e.strerror})") from e
    try:
        data = yaml.load(text, Loader=_LOADER)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}:{where} invalid YAML ({getattr(e, 'problem', e)})") from e
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping at top level, got {type(data).__name__}")
    return data


def _schema(name: str) -> dict:
    return yaml.load(_schema_path(name).read_text(), Loader=_LOADER)


def validate(data: dict, schema, path) -> dict:
    """Validate ``data`` against ``workflow/schemas/{schema}.schema.yaml``.

    Parameters
    ----------
    data : dict
        Content of the file.
    schema : str or dict
        Schema name (``config``, ``mission``, ``scenario``), or the schema itself.
    path : path-like or str
        The file (or option) the data come from, named in the error.

    Returns
    -------
    dict
        ``data``.

    Raises
    ------
    ConfigError
        Naming the file, the key path and what was expected; unknown keys are named as such.
    """
    import jsonschema

    sch = _schema(schema) if isinstance(schema, str) else schema
    validator = jsonschema.Draft202012Validator(sch)
    errors = sorted(validator.iter_errors(data), key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
    if errors:
        e = errors[0]
        key = ".".join(str(k) for k in e.absolute_path) or "<top>"
        if e.validator == "additionalProperties":
            extra = sorted(set(e.instance) - set(e.schema.get("properties", {})))
            raise ConfigError(f"{path}: unknown key {key + '.' if key != '<top>' else ''}{extra[0]} "
                              f"(expected one of: {', '.join(sorted(e.schema.get('properties', {})))})")
        raise ConfigError(f"{path}: key {key}: {e.message}")
    return data


def analysis_setting_names() -> tuple:
    """Names of the configuration's ``analysis`` settings (from its schema), the keys a mission may override.

    Returns
    -------
    tuple of str
    """
    return tuple(sorted(_schema("config")["properties"]["analysis"]["properties"]))


def mission_analysis(analysis: dict, mission_spec: dict) -> dict:
    """The configuration's ``analysis`` settings with a mission's own ``analysis:`` overrides applied.

    A mission file may replace any analysis setting for its flight (e.g. ``phases``, flight phases
    over its own burn); the keys it does not give keep the configuration's values.

    Parameters
    ----------
    analysis : dict
        The configuration's ``analysis`` section.
    mission_spec : dict
        A mission file's content.

    Returns
    -------
    dict
        A new dict (the inputs are not changed).
    """
    over = mission_spec.get("analysis") or {}
    if not isinstance(over, dict):
        raise ConfigError(f"mission {mission_spec.get('mission')!r}: key analysis: expected a mapping of analysis "
                          f"settings, got {type(over).__name__}")
    unknown = sorted(set(over) - set(analysis))
    if unknown:
        raise ConfigError(f"mission {mission_spec.get('mission')!r}: key analysis: unknown setting(s) {unknown} "
                          f"(the configuration's analysis settings are {sorted(analysis)})")
    return {**analysis, **over}


def load_config(path="config/config.yaml") -> dict:
    """Load and validate the workflow configuration.

    Parameters
    ----------
    path : path-like or mapping
        ``config/config.yaml``, or configuration sections already loaded (a stage's
        settings, validated by :func:`validate_settings`).

    Returns
    -------
    dict
    """
    if isinstance(path, Mapping):
        return validate_settings(dict(path), "settings")
    return validate(load_yaml(path), "config", path)


def _settings_schema() -> dict:
    """The configuration schema with no required section (and no required hypothesis)."""
    sch = copy.deepcopy(_schema("config"))
    sch.pop("required", None)
    sch["properties"]["hypotheses"].pop("required", None)
    return sch


def validate_settings(data: dict, where) -> dict:
    """Validate configuration sections given to one stage (a slice of ``config.yaml``).

    Every section present must be complete and valid as in the configuration file;
    sections may be missing, and ``hypotheses`` may hold only some hypotheses.

    Parameters
    ----------
    data : dict
        The sections, e.g. ``{"analysis": {...}, "hypotheses": {"delay": {...}}}``.
    where : str
        Where they come from (named in the error).

    Returns
    -------
    dict
        ``data``.

    Raises
    ------
    ConfigError
        As :func:`validate`.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping of configuration sections, got {type(data).__name__}")
    return validate(data, _settings_schema(), where)


def settings_from_json(text: str, where="--settings") -> dict:
    """Configuration sections from a JSON string (what a workflow rule passes to its stage).

    Parameters
    ----------
    text : str
        JSON object of configuration sections.
    where : str
        Option name, for the error.

    Returns
    -------
    dict

    Raises
    ------
    ConfigError
        Invalid JSON, or sections that do not validate (:func:`validate_settings`).
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise ConfigError(f"{where}: invalid JSON ({e.msg} at character {e.pos})") from e
    return validate_settings(data, where)


def _convert(value, schema: dict, defs: dict):
    """``value`` with strings converted to the types ``schema`` expects (recursively)."""
    if "$ref" in schema:
        schema = {**defs[schema["$ref"].rsplit("/", 1)[-1]], **{k: v for k, v in schema.items() if k != "$ref"}}
    kind = schema.get("type")
    if isinstance(value, str):
        try:
            if kind == "integer":
                return int(value)
            if kind == "number":
                return float(value)
        except ValueError:
            return value
        if kind == "boolean" and value.lower() in ("true", "false"):
            return value.lower() == "true"
        return value
    if isinstance(value, dict) and kind == "object":
        props = schema.get("properties", {})
        return {k: _convert(v, props[k], defs) if k in props else v for k, v in value.items()}
    if isinstance(value, list) and kind == "array" and isinstance(schema.get("items"), dict):
        return [_convert(v, schema["items"], defs) for v in value]
    return value


def coerce_overrides(config: dict, overrides: Mapping) -> dict:
    """Convert the values given on Snakemake's command line (``--config key=value``) to the schema's types.

    Snakemake reads nested ``--config`` values (``analysis={band_halfwidth: 0.5}``) as
    strings; each overridden key of ``config`` is converted to the type the configuration
    schema expects there (integer, number, boolean), recursively. Keys not overridden are
    left alone, so a string in a configuration file where a number is expected still fails
    validation.

    Parameters
    ----------
    config : dict
        The configuration after Snakemake merged the overrides in (modified in place).
    overrides : mapping
        The ``--config`` values (Snakemake's ``workflow.config_settings.overwrite_config``).

    Returns
    -------
    dict
        ``config``.
    """
    sch = _schema("config")
    defs = sch.get("$defs", {})

    def walk(cfg, over, schema):
        props = schema.get("properties", {})
        for k, v in over.items():
            if k not in props or k not in cfg:
                continue
            sub = props[k]
            if "$ref" in sub:
                sub = {**defs[sub["$ref"].rsplit("/", 1)[-1]], **{a: b for a, b in sub.items() if a != "$ref"}}
            if isinstance(v, Mapping) and isinstance(cfg[k], dict) and sub.get("type") == "object":
                walk(cfg[k], v, sub)
            else:
                cfg[k] = _convert(cfg[k], sub, defs)

    walk(config, overrides, sch)
    return config
