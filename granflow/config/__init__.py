"""Run configuration: schema (built from the plugin registry) and loading."""
from granflow.config.loader import ConfigError, apply_overrides, dump_yaml, load_config, validate
from granflow.config.schema import config_model

__all__ = ["ConfigError", "apply_overrides", "config_model", "dump_yaml", "load_config", "validate"]
