"""ENU/FLU <-> NED/FRD conversions of poses and body vectors (mass_sim/frames.py)."""

import math

import numpy as np
import pytest

from mass_sim.frames import enu_pose_from_ned, flu_from_frd, frd_from_flu, ned_pose_from_enu
from mass_sim.kinematics import earth_from_body, wrap_to_pi

# One subtraction from pi/2 and one wrap: a few ulps of the angles involved.
ROUND_OFF = 1e-12


def _random_vectors(seed, count=1000):
    """Poses or body vectors with components in +-100 and yaw in [-pi, pi)."""
    rng = np.random.default_rng(seed)
    vectors = rng.uniform(-100.0, 100.0, (count, 3))
    vectors[:, 2] = rng.uniform(-math.pi, math.pi, count)
    return [tuple(float(value) for value in row) for row in vectors]


def _angle_difference(a, b):
    return abs(wrap_to_pi(a - b))


def test_pose_round_trips_are_identity():
    for pose in _random_vectors(seed=1):
        for there, back in ((ned_pose_from_enu, enu_pose_from_ned),
                            (enu_pose_from_ned, ned_pose_from_enu)):
            x, y, yaw = back(there(pose))
            assert (x, y) == pose[:2]  # a swap: exact
            assert _angle_difference(yaw, pose[2]) < ROUND_OFF


def test_body_round_trips_are_exact_identity():
    for body in _random_vectors(seed=2):
        assert frd_from_flu(flu_from_frd(body)) == body
        assert flu_from_frd(frd_from_flu(body)) == body


def test_yaw_is_wrapped_into_minus_pi_to_pi():
    for pose in _random_vectors(seed=3):
        for convert in (ned_pose_from_enu, enu_pose_from_ned):
            assert -math.pi <= convert(pose)[2] < math.pi


@pytest.mark.parametrize(("yaw_ned", "yaw_enu"), [
    (0.0, math.pi / 2.0),                # heading north
    (math.pi / 2.0, 0.0),                # heading east
    (-math.pi / 2.0, -math.pi),          # heading west (pi wraps to -pi)
    (-math.pi, -math.pi / 2.0),          # heading south
])
def test_known_headings(yaw_ned, yaw_enu):
    assert ned_pose_from_enu((0.0, 0.0, yaw_enu))[2] == pytest.approx(yaw_ned, abs=ROUND_OFF)
    assert enu_pose_from_ned((0.0, 0.0, yaw_ned))[2] == pytest.approx(yaw_enu, abs=ROUND_OFF)


def test_a_point_east_and_a_point_north():
    # 10 m east is ENU x = 10, NED y = 10; 5 m north is ENU y = 5, NED x = 5.
    assert ned_pose_from_enu((10.0, 0.0, 0.0))[:2] == (0.0, 10.0)
    assert ned_pose_from_enu((0.0, 5.0, 0.0))[:2] == (5.0, 0.0)
    assert enu_pose_from_ned((0.0, 10.0, 0.0))[:2] == (10.0, 0.0)


def test_body_vectors_flip_lateral_and_yaw_components():
    # 2 m/s forward, 1 m/s to port (FLU +y) turning left (FLU +r) is FRD (2, -1, -r).
    assert frd_from_flu((2.0, 1.0, 0.3)) == (2.0, -1.0, -0.3)
    # A wrench pushing to starboard with a clockwise (seen from above) moment: FRD +Y, +N.
    assert flu_from_frd((5.0, 3.0, 0.7)) == (5.0, -3.0, -0.7)


def test_earth_velocity_agrees_in_both_conventions():
    """Moving for 1 s in ENU with FLU velocities lands where NED/FRD kinematics puts it.

    Earth velocity = J(yaw) body velocity in either convention (both are right-handed, z
    along the yaw axis). Step the ENU pose by it, convert both poses to NED: their
    difference must be the NED/FRD earth velocity (the map is affine in x, y and yaw).
    """
    rng = np.random.default_rng(4)
    for pose_enu, body_flu in zip(_random_vectors(seed=5), _random_vectors(seed=6)):
        body_flu = (body_flu[0], body_flu[1], float(rng.uniform(-1.0, 1.0)))
        velocity_enu = earth_from_body(pose_enu[2], body_flu)
        moved_enu = tuple(p + v for p, v in zip(pose_enu, velocity_enu))
        pose_ned, moved_ned = ned_pose_from_enu(pose_enu), ned_pose_from_enu(moved_enu)
        velocity_ned = earth_from_body(pose_ned[2], frd_from_flu(body_flu))
        # Positions up to 100 + 141 m: round-off of a few ulps of those.
        np.testing.assert_allclose(np.subtract(moved_ned[:2], pose_ned[:2]), velocity_ned[:2],
                                   rtol=0, atol=1e-12)
        assert _angle_difference(moved_ned[2] - pose_ned[2], velocity_ned[2]) < ROUND_OFF


# --- 3-D ---------------------------------------------------------------------------------

def _rotate(q, v):
    """v rotated by the unit quaternion q (x, y, z, w)."""
    from mass_sim.frames import quaternion_product
    x, y, z, w = q
    rotated = quaternion_product(quaternion_product(q, (*v, 0.0)), (-x, -y, -z, w))
    return rotated[:3]


def test_orientation_conversion_agrees_with_the_planar_yaw():
    from mass_sim.frames import ned_frd_orientation
    from mass_sim.kinematics import quaternion_to_yaw, yaw_to_quaternion
    for yaw_e in np.linspace(-3.0, 3.0, 13):
        q_ned = ned_frd_orientation(yaw_to_quaternion(float(yaw_e)))
        assert abs(q_ned[0]) < 1e-15 and abs(q_ned[1]) < 1e-15  # still a pure yaw
        assert _angle_difference(quaternion_to_yaw(q_ned), ned_pose_from_enu(
            (0.0, 0.0, float(yaw_e)))[2]) < ROUND_OFF


def test_orientation_conversion_maps_body_axes_physically():
    """A tilted ship: its FRD forward and down axes, seen in NED, are its FLU forward and
    up axes seen in ENU, converted (and the result is a unit quaternion)."""
    from mass_sim.frames import FRD_FROM_FLU, NED_FROM_ENU, ned_frd_orientation, permute
    rng = np.random.default_rng(5)
    for _ in range(200):
        q = rng.normal(size=4)
        q_enu = tuple(float(c) for c in q / np.linalg.norm(q))
        q_ned = ned_frd_orientation(q_enu)
        assert abs(sum(c * c for c in q_ned) - 1.0) < 1e-12
        for body_flu in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
            in_enu = _rotate(q_enu, body_flu)
            in_ned = _rotate(q_ned, permute(body_flu, FRD_FROM_FLU))
            np.testing.assert_allclose(in_ned, permute(in_enu, NED_FROM_ENU), atol=1e-12)


def test_covariance_conversion_is_the_sandwich_product():
    from mass_sim.frames import FRD_FROM_FLU, NED_FROM_ENU, permute_covariance
    rng = np.random.default_rng(6)
    a = rng.normal(size=(6, 6))
    covariance = (a @ a.T).ravel().tolist()
    for permutation in (NED_FROM_ENU, FRD_FROM_FLU):
        p = np.zeros((3, 3))
        for row, (index, sign) in enumerate(permutation):
            p[row, index] = sign
        b = np.kron(np.eye(2), p)
        expected = b @ np.asarray(covariance).reshape(6, 6) @ b.T
        np.testing.assert_array_equal(np.asarray(permute_covariance(covariance, permutation)),
                                      expected.ravel())
        assert permute_covariance(permute_covariance(covariance, permutation),
                                  permutation) == covariance
