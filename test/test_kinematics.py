"""J(psi), body/earth conversions, angle wrapping, yaw unwrapping and yaw quaternions.

Spec: docs/model-and-laws.md, "Frames and state".
"""

import math

import numpy as np
import pytest

from mass_sim.frames import quaternion_product
from mass_sim.kinematics import (
    body_from_earth,
    earth_from_body,
    quaternion_to_yaw,
    rotation_matrix,
    unwrap_yaw,
    wrap_to_pi,
    yaw_to_quaternion,
)

# A handful of ulps of the numbers involved (|values| <= ~100): double rounding only.
ROUND_OFF = 1e-12


def _random_headings_and_vectors(seed, count=200):
    rng = np.random.default_rng(seed)
    psis = rng.uniform(-4.0 * math.pi, 4.0 * math.pi, count)
    vectors = rng.uniform(-100.0, 100.0, (count, 3))
    return zip(psis, vectors)


def test_rotation_matrix_matches_spec_entries():
    psi = 0.7
    c, s = math.cos(psi), math.sin(psi)
    expected = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    # Entries are single cos/sin evaluations: exact up to round-off.
    np.testing.assert_allclose(np.array(rotation_matrix(psi)), expected, rtol=0, atol=1e-15)


def test_earth_from_body_rotates_surge_to_heading_direction():
    # A pure surge of 2 m/s at psi = 90 deg (heading east in NED) is 2 m/s east.
    earth = earth_from_body(math.pi / 2.0, (2.0, 0.0, 0.3))
    # cos(pi/2) is 6e-17, not 0: round-off only.
    np.testing.assert_allclose(earth, (0.0, 2.0, 0.3), rtol=0, atol=1e-15)


def test_earth_from_body_equals_rotation_matrix_product():
    for psi, body in _random_headings_and_vectors(seed=1):
        expected = np.array(rotation_matrix(psi)) @ body
        np.testing.assert_allclose(earth_from_body(psi, tuple(body)), expected,
                                   rtol=0, atol=ROUND_OFF)


def test_body_from_earth_equals_transposed_rotation_matrix_product():
    for psi, earth in _random_headings_and_vectors(seed=2):
        expected = np.array(rotation_matrix(psi)).T @ earth
        np.testing.assert_allclose(body_from_earth(psi, tuple(earth)), expected,
                                   rtol=0, atol=ROUND_OFF)


def test_body_from_earth_inverts_earth_from_body_for_random_headings():
    for psi, body in _random_headings_and_vectors(seed=3):
        back = body_from_earth(psi, earth_from_body(psi, tuple(body)))
        np.testing.assert_allclose(back, body, rtol=0, atol=ROUND_OFF)


def test_earth_from_body_inverts_body_from_earth_for_random_headings():
    for psi, earth in _random_headings_and_vectors(seed=4):
        back = earth_from_body(psi, body_from_earth(psi, tuple(earth)))
        np.testing.assert_allclose(back, earth, rtol=0, atol=ROUND_OFF)


def test_rotation_matrix_is_orthogonal_with_unit_determinant_for_every_heading():
    for psi in np.linspace(-2.0 * math.pi, 2.0 * math.pi, 721):
        j = np.array(rotation_matrix(psi))
        # Products of unit-size cos/sin: a few ulps.
        np.testing.assert_allclose(j @ j.T, np.eye(3), rtol=0, atol=1e-15)
        assert np.linalg.det(j) == pytest.approx(1.0, abs=1e-15)


def test_wrap_to_pi_maps_into_half_open_range_and_keeps_the_angle():
    angles = np.linspace(-50.0, 50.0, 100_001)
    wrapped = wrap_to_pi(angles)
    assert np.all(wrapped >= -math.pi)
    assert np.all(wrapped < math.pi)
    # The wrapped angle differs by a whole number of turns; turns ~ 8, so 1e-12 is round-off.
    turns = (angles - wrapped) / (2.0 * math.pi)
    np.testing.assert_allclose(turns, np.round(turns), rtol=0, atol=1e-12)


def test_wrap_to_pi_sends_plus_pi_to_minus_pi_and_keeps_minus_pi():
    # The range is [-pi, pi): both ends are the same angle and must give -pi exactly.
    assert wrap_to_pi(math.pi) == -math.pi
    assert wrap_to_pi(-math.pi) == -math.pi
    assert wrap_to_pi(3.0 * math.pi) == -math.pi


def test_wrap_to_pi_keeps_angles_already_in_range():
    for angle in (-3.0, -1.0, 0.0, 0.5, 3.0):
        # (angle + pi) - pi costs at most one rounding of numbers ~ 2 pi.
        assert wrap_to_pi(angle) == pytest.approx(angle, abs=1e-15)


def test_wrap_to_pi_never_returns_pi_just_below_minus_pi():
    # One ulp below -pi is an angle just below +pi after wrapping, never +pi itself:
    # the documented range is [-pi, pi).
    just_below = math.nextafter(-math.pi, -math.inf)
    assert wrap_to_pi(just_below) < math.pi
    assert wrap_to_pi(np.array([just_below]))[0] < math.pi


@pytest.mark.parametrize("rate", [0.37, -0.37])
def test_unwrap_yaw_follows_a_ramp_through_many_turns_from_wrapped_samples(rate):
    times = np.arange(0.0, 400.0, 0.5)  # |rate * dt| = 0.185 rad << pi between samples
    true_yaw = 0.2 + rate * times  # ~ 23 turns
    unwrapped = [wrap_to_pi(true_yaw[0])]
    for angle in true_yaw[1:]:
        unwrapped.append(unwrap_yaw(unwrapped[-1], wrap_to_pi(angle)))
    # Round-off of angles up to ~150 rad accumulated over 800 samples: far below 1e-9.
    np.testing.assert_allclose(unwrapped, true_yaw, rtol=0, atol=1e-9)


def test_unwrap_yaw_moves_a_measurement_by_whole_turns_to_within_pi_of_previous():
    # Previous 10 rad (1.59 turns); measured -2.5 rad is the same angle as 10.066 rad.
    result = unwrap_yaw(10.0, -2.5)
    # One wrap of numbers ~ 10: round-off.
    assert result == pytest.approx(-2.5 + 2.0 * math.pi * 2, abs=1e-12)
    assert abs(result - 10.0) <= math.pi


def test_yaw_to_quaternion_is_a_unit_rotation_about_z():
    x, y, z, w = yaw_to_quaternion(1.2)
    assert (x, y) == (0.0, 0.0)
    # Half-angle sin/cos: round-off only.
    assert z == pytest.approx(math.sin(0.6), abs=1e-15)
    assert w == pytest.approx(math.cos(0.6), abs=1e-15)


def test_yaw_quaternion_yaw_round_trip_over_minus_pi_to_pi():
    for psi in np.linspace(-math.pi, math.pi, 721, endpoint=False):
        # atan2 of half-angle products: a few ulps.
        assert quaternion_to_yaw(yaw_to_quaternion(psi)) == pytest.approx(psi, abs=1e-14)


def _axis_quaternion(axis, angle):
    components = [0.0, 0.0, 0.0]
    components[axis] = math.sin(0.5 * angle)
    return (*components, math.cos(0.5 * angle))


def test_quaternion_to_yaw_keeps_yaw_of_zyx_quaternion_with_roll_and_pitch():
    rng = np.random.default_rng(5)
    for _ in range(500):
        yaw = rng.uniform(-math.pi, math.pi)
        pitch = rng.uniform(-1.3, 1.3)  # away from the gimbal lock at +-pi/2
        roll = rng.uniform(-math.pi, math.pi)
        # ZYX: q = q_z(yaw) q_y(pitch) q_x(roll).
        q = quaternion_product(_axis_quaternion(2, yaw),
                                quaternion_product(_axis_quaternion(1, pitch),
                                                    _axis_quaternion(0, roll)))
        # Compare as angles: yaw near +-pi may come back on the other end.
        assert abs(wrap_to_pi(quaternion_to_yaw(q) - yaw)) < 1e-12
