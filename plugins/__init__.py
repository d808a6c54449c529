"""granflow's built-in plugins, published through the ``granflow`` entry point (``builtin``)
exactly as a third-party package would publish its own."""
from __future__ import annotations

from granflow.plugin_api import hookimpl


@hookimpl
def granflow_contact_models():
    from granflow_plugins.contact.hertz import Hertz
    from granflow_plugins.contact.hooke import Hooke
    from granflow_plugins.contact.hysteretic import Hysteretic
    from granflow_plugins.contact.luding import Luding

    return [Hooke, Hertz, Hysteretic, Luding]


@hookimpl
def granflow_damping_schemes():
    from granflow_plugins.damping.local import LocalDamping
    from granflow_plugins.damping.mass_viscous import MassViscousDamping
    from granflow_plugins.damping.viscous import ViscousDamping

    return [ViscousDamping, LocalDamping, MassViscousDamping]


@hookimpl
def granflow_wall_drivers():
    from granflow_plugins.walls.constant import ConstantVelocity
    from granflow_plugins.walls.pulsed import Pulsed
    from granflow_plugins.walls.servo import Servo
    from granflow_plugins.walls.shear_lid import ShearLid
    from granflow_plugins.walls.sinusoidal import Sinusoidal

    return [Sinusoidal, Pulsed, ConstantVelocity, Servo, ShearLid]


@hookimpl
def granflow_diagnostics():
    from granflow_plugins.diagnostics.arching import Arching
    from granflow_plugins.diagnostics.collisions import CollisionRecorder
    from granflow_plugins.diagnostics.energy import EnergyBalance
    from granflow_plugins.diagnostics.flow import Flow
    from granflow_plugins.diagnostics.pictures import Pictures
    from granflow_plugins.diagnostics.porosity import Porosity
    from granflow_plugins.diagnostics.python_hook import PythonHook
    from granflow_plugins.diagnostics.shear_cell import ShearCell
    from granflow_plugins.diagnostics.snapshots import Snapshots
    from granflow_plugins.diagnostics.timeseries import TimeSeries
    from granflow_plugins.diagnostics.unbalanced import UnbalancedForce
    from granflow_plugins.diagnostics.wall_forces import WallForces

    return [EnergyBalance, CollisionRecorder, TimeSeries, Snapshots, PythonHook, Flow,
            WallForces, Porosity, UnbalancedForce, Pictures, ShearCell, Arching]


@hookimpl
def granflow_submodels():
    from granflow_plugins.contact_damping.dashpots import Dashpots
    from granflow_plugins.contact_damping.mass_viscous import MassViscousSlot
    from granflow_plugins.contact_damping.tsuji import Tsuji
    from granflow_plugins.contact_damping.viscoelastic import Viscoelastic
    from granflow_plugins.contact_damping.viscous import ViscousSlot
    from granflow_plugins.normal.hertz import HertzNormal
    from granflow_plugins.normal.hertz_pfc import PfcHertzNormal
    from granflow_plugins.normal.hooke import HookeNormal
    from granflow_plugins.normal.hysteretic import HystereticNormal
    from granflow_plugins.normal.luding import LudingNormal
    from granflow_plugins.rolling.epsd import Epsd
    from granflow_plugins.rolling.sds import RollingSds
    from granflow_plugins.tangential.hertz_pfc import PfcHertzTangential
    from granflow_plugins.tangential.linear_history import LinearHistory
    from granflow_plugins.tangential.mindlin import Mindlin
    from granflow_plugins.twisting.marshall import Marshall
    from granflow_plugins.twisting.sds import TwistingSds

    return [HookeNormal, HertzNormal, PfcHertzNormal, HystereticNormal, LudingNormal,
            ViscousSlot, MassViscousSlot, Viscoelastic, Tsuji, LinearHistory, PfcHertzTangential,
            Mindlin, Epsd, RollingSds, TwistingSds, Marshall, Dashpots]
