"""granflow-linear-cohesion: publishes the ``linear_cohesion`` contact law to granflow, as a
whole-law contact model (``model.py``, the 2D engine) and as a normal-slot sub-model
(``slot_model.py``, one source for 2D and 3D)."""
from granflow.plugin_api import hookimpl

__version__ = "0.2.0"


@hookimpl
def granflow_contact_models():
    from granflow_linear_cohesion.model import LinearCohesion

    return [LinearCohesion]


@hookimpl
def granflow_submodels():
    from granflow_linear_cohesion.slot_model import LinearCohesionNormal

    return [LinearCohesionNormal]
