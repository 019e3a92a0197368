"""Shared fixtures: the paper's guideway and vehicle (formulation note, Sec. 4)."""

import pytest

import vsi


@pytest.fixture(scope="session")
def paper_guideway():
    return vsi.Guideway(spans=[24.0], EI=1.0e9, EA=5.0e9, mass_per_length=1250.0,
                        layout="simply_supported")


@pytest.fixture(scope="session")
def paper_wheel():
    return vsi.Vehicle(model="wheel", mass=3000.0, rotary_inertia=135.0, wheel_radius=0.3,
                       offset=0.9, force_x=0.0, force_y=-600e3, torque=0.0)
