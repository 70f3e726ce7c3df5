"""A replay keeps only the keyframes a body's motion needs (scene3d.keyframes): what is
left reproduces the record within the tolerances, and a still body costs two."""

import numpy as np

from somabot.viz import scene3d

T = np.arange(0, 60, 0.04)  # a minute of robot time at 25 samples a second
STILL = np.tile([1.0, 0.0, 0.0, 0.0], (len(T), 1))


def _replayed(keep, values):
    return np.stack([np.interp(T, T[keep], values[keep, i]) for i in range(values.shape[1])],
                    axis=1)


def test_a_still_body_costs_two_keyframes():
    keep = scene3d.keyframes(T, np.zeros((len(T), 3)), STILL, range(len(T)))
    assert keep == [0, len(T) - 1]


def test_moves_between_rests_keep_their_corners_and_nothing_else():
    x = np.interp(T, [0, 10, 12, 40, 41, 60], [0, 0, 0.1, 0.1, 0.3, 0.3])
    pos = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    keep = scene3d.keyframes(T, pos, STILL, range(len(T)))
    assert len(keep) <= 8, [round(T[k], 2) for k in keep]
    err = np.linalg.norm(_replayed(keep, pos) - pos, axis=1).max()
    assert err <= scene3d.TOLERANCE_M


def test_a_curved_motion_is_reproduced_within_the_tolerance():
    rng = np.random.default_rng(3)
    pos = np.cumsum(rng.normal(0, 0.0004, (len(T), 3)), axis=0)  # a wandering body
    keep = scene3d.keyframes(T, pos, STILL, range(len(T)))
    assert len(keep) < len(T)
    err = np.linalg.norm(_replayed(keep, pos) - pos, axis=1).max()
    assert err <= scene3d.TOLERANCE_M * 1.0001


def test_a_turn_is_kept():
    angle = np.interp(T, [0, 20, 30, 60], [0, 0, np.pi / 2, np.pi / 2])
    quats = np.stack([np.cos(angle / 2), np.zeros_like(T), np.zeros_like(T),
                      np.sin(angle / 2)], axis=1)
    keep = scene3d.keyframes(T, np.zeros((len(T), 3)), quats, range(len(T)))
    times = T[keep]
    assert 3 < len(keep) < 60
    assert any(abs(t - 20) < 0.1 for t in times) and any(abs(t - 30) < 0.1 for t in times)
