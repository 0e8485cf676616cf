"""The MARS finger's lean paths give the reference numbers bit for bit (``==``).

The plant computes the joints' placements itself (:func:`planar_placements`), reuses
the contacts of a sample for the next step, writes its external forces in place, skips
a base acceleration it has written already, and samples its board on floats: each is
held here to the computation it replaces.
"""

import copy
import math

import numpy as np
import pinocchio as pin
import pytest

from interact import load_robot
from interact.sim.fsr import KG_FORCE_N, FsrBoard, pad_shares
from interact.sim.underactuated_finger import (
    HORIZONTAL_FINGER,
    Cylinder,
    FingerSensors,
    GraspedObject,
    UnderactuatedFinger,
    mars_skin,
    planar_placements,
)
from interact.types import Command

BOTTLE = Cylinder((0.05, 0.045), 0.035)


@pytest.fixture(scope="module")
def finger():
    return load_robot("mars_finger")


def test_planar_placements_are_pinocchios_forward_kinematics_to_the_bit(finger):
    model = finger.model
    data = model.createData()
    offsets = [float(model.jointPlacements[j].translation[2]) for j in (1, 2, 3)]
    rng = np.random.default_rng(4)
    for k in range(3000):
        q = rng.uniform(-4.0, 4.0, 3) if k % 2 else rng.uniform(-0.2, 1.8, 3)
        pin.forwardKinematics(model, data, q)
        mine = planar_placements(q.tolist(), offsets)
        for joint in (1, 2, 3):
            h = data.oMi[joint].homogeneous
            assert mine[joint - 1] == (h[0, 0], h[0, 2], h[2, 0], h[2, 2], h[0, 3], h[2, 3])


def _ramp(t):
    """A base jerk that rests, ramps, holds and ramps back (m/s^2, world)."""
    s = min(max((t - 0.3) / 0.05, 0.0), 1.0) - min(max((t - 0.45) / 0.05, 0.0), 1.0)
    return (0.0, 0.0, 20.0 * s)


def _plant(finger, **options):
    grasped = GraspedObject(
        BOTTLE,
        taper_rad=0.02,
        deformation=lambda t: 1e-4 * min(t, 0.5),
        release_time_s=0.2,
    )
    sensors = FingerSensors(mars_skin(finger), seed=3)
    return UnderactuatedFinger(
        finger, grasped, sensors=sensors, base_rotation=HORIZONTAL_FINGER, **options
    )


def _reference_step(plant, t, h):
    """The plant's step with the contacts and the gravity recomputed at every step."""
    plant._contacts_step = -1
    plant._gravity._written = None
    UnderactuatedFinger._physics_step(plant, t, h)


def test_a_run_equals_the_run_that_recomputes_contacts_and_gravity_every_step(finger, monkeypatch):
    lean = _plant(finger, base_acceleration=_ramp)
    reference = _plant(finger, base_acceleration=_ramp)
    monkeypatch.setattr(reference, "_physics_step", lambda t, h: _reference_step(reference, t, h))
    for k in range(700):
        torque = Command(np.array([0.9 if k < 400 else 0.3 * math.sin(0.05 * k)]))
        for plant in (lean, reference):
            plant.apply(torque)
            plant.advance(1e-3)
        assert np.array_equal(lean.truth().vector, reference.truth().vector)
        assert np.array_equal(lean.observe().signals.vector, reference.observe().signals.vector)
    assert lean.truth()["grasp_force"] > 1.0 and lean.truth()["slip"] != 0.0


def test_a_copied_finger_continues_exactly_as_the_original(finger):
    """The plant writes its external forces through views: a copy must write its own."""
    original = _plant(finger, base_acceleration=_ramp)
    original.apply(Command(np.array([0.9])))
    original.advance(0.25)
    copied = copy.deepcopy(original)
    for plant in (original, copied):
        plant.advance(0.3)
    assert original.truth()["grasp_force"] > 1.0
    assert np.array_equal(copied.truth().vector, original.truth().vector)
    assert np.array_equal(copied.observe().signals.vector, original.observe().signals.vector)


def _elliptic_cdf(u):
    u = -1.0 if u < -1.0 else 1.0 if u > 1.0 else u
    return 0.5 + (u * math.sqrt(1.0 - u * u) + math.asin(u)) / math.pi


def test_pad_shares_equal_the_clipped_closed_form():
    rng = np.random.default_rng(5)
    centres, lengths = [0.017, 0.035, 0.053], [0.012, 0.012, 0.008]
    for _ in range(5000):
        contact, half_width = rng.uniform(-0.01, 0.07), rng.uniform(1e-4, 0.03)
        expected = [
            _elliptic_cdf((c + 0.5 * n - contact) / half_width)
            - _elliptic_cdf((c - 0.5 * n - contact) / half_width)
            for c, n in zip(centres, lengths, strict=True)
        ]
        assert pad_shares(contact, half_width, centres, lengths) == expected


def _vectorised_sample(board: FsrBoard, forces, rng):
    """The board's sample as arrays: eq 3 inverted, eq 1, noise, rails, ADC."""
    skin = board.skin
    p1 = np.array([c.p1_kohm_kg for c in board.curves])
    q1 = np.array([c.q1_kohm for c in board.curves])
    r2 = np.array([t.amplifier.feedback_kohm(skin.power_grasp) for t in skin.taxels])
    supply = np.array([t.amplifier.supply_v for t in skin.taxels])
    lsb = supply / (2**skin.adc_bits - 1)
    forces_kg = np.maximum(np.asarray(forces, dtype=float), 0.0) / KG_FORCE_N
    volts = r2 * supply * forces_kg / (p1 - q1 * forces_kg)
    volts = volts + rng.normal(0.0, skin.noise_std_v, size=volts.shape)
    volts = np.clip(volts, 0.0, supply)
    return np.round(volts / lsb) * lsb


@pytest.mark.parametrize("power_grasp", [True, False])
def test_the_board_samples_on_floats_as_on_arrays(finger, power_grasp):
    board = mars_skin(finger, power_grasp=power_grasp).draw_board(np.random.default_rng(6))
    rng = np.random.default_rng(7)
    for k in range(2000):
        forces = rng.uniform(-5.0, 120.0, 8) * (rng.uniform(size=8) < 0.7)
        seed = 100 + k
        expected = _vectorised_sample(board, forces, np.random.default_rng(seed))
        assert board.read(forces.tolist(), np.random.default_rng(seed)) == expected.tolist()
        assert np.array_equal(board.sample(forces, np.random.default_rng(seed)), expected)
