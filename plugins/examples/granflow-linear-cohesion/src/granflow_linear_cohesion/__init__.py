"""granflow-linear-cohesion: publishes the ``linear_cohesion`` normal sub-model to granflow
(``model.py``: one source for 2D and 3D)."""
from granflow.plugin_api import hookimpl

__version__ = "0.3.0"


@hookimpl
def granflow_submodels():
    from granflow_linear_cohesion.model import LinearCohesion

    return [LinearCohesion]
