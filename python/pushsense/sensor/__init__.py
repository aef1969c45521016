"""The fingertip contact sensor (seed paper, Section 6.4 and Figure 15).

A horizontal disk (3 cm across) at the lower end of a vertical
stainless-steel beam held by the robot; two pairs of 350 ohm strain gauges
near the top of the beam, wired as two Wheatstone half bridges, measure its
bending along two orthogonal axes, and the contact's polar angle on the disk
follows from the two force components (exactly so only while contact
friction is small). With `bridges = 3` a torsion bridge measures the moment
about the beam's axis too, and the contact follows from force and moment
whatever the friction.

    import pushsense as ps
    from pushsense.sensor import sense, SensorParams, calibrate

    r = sense(scenario)                 # simulate the push, read it at 2000 Hz
    r.t, r.u, r.valid, r.u_true         # numpy arrays
    r.save("readings.json")             # {"t", "u", "valid", "u_true", "measurement", "noise"}
    r.readings(), r.forces()            # the observers' streams (angles, or forces)
    cal = calibrate(SensorParams())     # the bench: known loads at known angles
    cal.save("cal.json"); sense(scenario, calibration="cal.json")

Modules, in the order of the signal: `params` (the physical parameters),
`beam` (bending, the first mode, the finger's inertia), `model` (bridges,
card, ADC; contact geometry), `calibration` (bench and fit),
`contact_friction` (the bias the friction cone allows, and its correction),
`readings` (`sense`, its result, the static test), `plot`.
"""

from .beam import (
    bridge_sensitivity,
    effective_mass,
    natural_frequency,
    strain_per_newton,
    torsion_bridge_sensitivity,
    torsional_frequency,
)
from .calibration import Calibration, calibrate, fit_calibration, load_calibration
from .contact_friction import FrictionCorrection, correct_friction_bias, friction_angle, friction_bias
from .params import ERROR_SOURCES, SensorParams, load_params
from .plot import plot_sensed
from .readings import SenseResult, sense, static_accuracy, static_readings

__all__ = [
    "Calibration",
    "ERROR_SOURCES",
    "FrictionCorrection",
    "SenseResult",
    "SensorParams",
    "bridge_sensitivity",
    "calibrate",
    "correct_friction_bias",
    "effective_mass",
    "fit_calibration",
    "friction_angle",
    "friction_bias",
    "load_calibration",
    "load_params",
    "natural_frequency",
    "plot_sensed",
    "sense",
    "static_accuracy",
    "static_readings",
    "strain_per_newton",
    "torsion_bridge_sensitivity",
    "torsional_frequency",
]
