"""granflow-linear-cohesion: publishes the ``linear_cohesion`` contact model to granflow."""
from granflow.plugin_api import hookimpl

__version__ = "0.1.0"


@hookimpl
def granflow_contact_models():
    from granflow_linear_cohesion.model import LinearCohesion

    return [LinearCohesion]
