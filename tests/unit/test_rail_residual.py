"""The residual rail oscillator: what a truncated modal basis leaves out of the rails'
point receptance (``ModalBasis.rail_residual``, modal truncation augmentation; Dickens,
Nakagawa & Wittbrodt, Comput. Struct. 62, 1997).

The reference is the assembled finite-element model itself, solved directly: its static
flexibility K⁻¹ and its harmonic receptance (K − ω²M + iωC)⁻¹ for the consistent load
of a unit force at a rail point between two nodes (the Hermite weights of the rail
element). The modes are mass-normalised with Exudyn's modal damping (2ζω plus the
projected pad and ballast damping Φᵀ C Φ).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as sla

from railbridge.config import load
from railbridge.paths import models_dir, resolve_data_file
from railbridge.structure.model import build_model
from railbridge.structure.reduction import basis_from_model, rail_load_vector, track_lateral_modes


@pytest.fixture(scope="module")
def piece():
    """One span on its bearings (no piers) with 10 m of plain track either side."""
    bridge = load(models_dir() / "bridges" / "viaduct_22x25.toml")
    track = load(resolve_data_file(bridge.track, "tracks"))
    one = dataclasses.replace(bridge, spans=dataclasses.replace(bridge.spans, count=1),
                              piers=dataclasses.replace(bridge.piers, heights=()))
    track = dataclasses.replace(track, approach_before=10.0, approach_after=10.0)
    model = build_model(one, track, "full")
    basis = basis_from_model(model, 30.0, bridge.modal.damping_ratio)
    return model, basis


# a point on the approach track and one near the span's midspan, both between sleepers
POINTS = [(0, -5.3), (1, 12.8)]


@pytest.mark.parametrize("line,x", POINTS)
def test_static_flexibility_of_modes_plus_residual_is_the_fe_flexibility(piece, line, x):
    model, basis = piece
    lu = sla.splu(model.K.tocsc())
    K_r, _, _ = basis.rail_residual_at(line, x)
    phi = basis.at(line, np.array([x]))[0]  # (4, n_modes)
    for a, comp in enumerate((1, 2)):
        f = rail_load_vector(model, line, x, comp)
        full = f @ lu.solve(f)
        modal = float(np.sum(phi[comp] ** 2 / basis.omega**2))
        residual = np.linalg.inv(K_r)[a, a]
        # the modes alone miss a large part (the track's own modes lie above 30 Hz) ...
        assert modal < 0.9 * full
        # ... and the residual restores the finite-element flexibility (round-off only)
        assert modal + residual == pytest.approx(full, rel=1e-8)


def _receptance_errors(model, basis, line, x, comp, freqs):
    """|H| relative errors of the modes alone and of the modes plus residual oscillator
    against the direct harmonic solution, at each frequency."""
    a = comp - 1
    f = rail_load_vector(model, line, x, comp)
    phi = basis.at(line, np.array([x]))[0][comp]
    K_r, M_r, C_r = basis.rail_residual_at(line, x)
    D = basis.damping_matrix
    W2 = np.diag(basis.omega**2)
    err_modal, err_res = [], []
    for fr in freqs:
        om = 2 * np.pi * fr
        A = (model.K - om**2 * model.M + 1j * om * model.C).tocsc()
        h_full = f @ sla.spsolve(A, f.astype(complex))
        h_modal = phi @ np.linalg.solve(W2 - om**2 * np.eye(W2.shape[0]) + 1j * om * D, phi)
        h_res = np.linalg.inv(K_r - om**2 * M_r + 1j * om * C_r)[a, a]
        err_modal.append(abs(abs(h_modal) / abs(h_full) - 1))
        err_res.append(abs(abs(h_modal + h_res) / abs(h_full) - 1))
    return np.array(err_modal), np.array(err_res)


@pytest.mark.parametrize("line,x", POINTS)
@pytest.mark.parametrize("comp", [1, 2])
def test_point_receptance_with_residual_oscillator(piece, line, x, comp):
    """Up to 40 Hz (irregularity wavelengths ≥ 3 m at 120 km/h reach 11 Hz) the modes
    plus oscillator follow the finite-element receptance |H| within 15 % (measured:
    0–13.6 %, the largest lateral at 40 Hz); the modes alone miss 26–100 % of it (the
    vertical receptance of the plain track entirely). Above, the oscillator's single
    resonance (62 Hz lateral, 70 Hz vertical) overshoots the track's broad one:
    measured 1.8–1.9× lateral at 60 Hz, 1.4× vertical, 1.6× both at 80 Hz, and
    1.2–1.4× at 100 Hz. That band carries the wheelset's bounce on the track; the
    coupled convergence benchmark measures what it does to the wheel forces."""
    model, basis = piece
    err_modal, err_res = _receptance_errors(model, basis, line, x, comp, [0.0, 10.0, 20.0, 30.0, 40.0])
    assert err_res.max() < 0.15
    assert err_modal[-1] > 0.8


@pytest.fixture(scope="module")
def piece_shifted(piece):
    """The same piece with the residual's harmonic Ritz vectors at 80 Hz."""
    model, _ = piece
    bridge = load(models_dir() / "bridges" / "viaduct_22x25.toml")
    return model, basis_from_model(model, 30.0, bridge.modal.damping_ratio, rail_residual_shifts_Hz=[80.0])


@pytest.mark.parametrize("line,x", POINTS)
def test_shifted_residual_keeps_the_static_flexibility_and_matches_the_vertical_receptance(piece, piece_shifted,
                                                                                          line, x):
    """With one shift (6 coordinates per wheel) the vertical point receptance of modes
    plus residual follows the finite-element one in complex value, not only in |H|:
    measured 0.1–0.2 % at 20 Hz, 2.4–4.2 % at 50 Hz, 0.1 % at the 80 Hz shift (9–15 %
    at 100 Hz), where the single oscillator is 19 %, 72–75 % off. Its static
    flexibility stays the static residual's."""
    model, basis = piece_shifted
    _, plain = piece
    assert basis.rail_residual_size == 6 and plain.rail_residual_size == 2
    K, M, C = basis.rail_residual_at(line, x)
    K1 = plain.rail_residual_at(line, x)[0]
    # the first two coordinates are the rail's displacement: their static flexibility
    np.testing.assert_allclose(np.linalg.inv(K)[:2, :2], np.linalg.inv(K1), rtol=1e-9, atol=0)
    f = rail_load_vector(model, line, x, 2)
    phi = basis.at(line, np.array([x]))[0][2]
    W2 = np.diag(basis.omega**2)
    errors = {}
    for fr in (10.0, 20.0, 50.0, 80.0):
        om = 2 * np.pi * fr
        h_full = f @ sla.spsolve((model.K - om**2 * model.M + 1j * om * model.C).tocsc(), f.astype(complex))
        h_modal = phi @ np.linalg.solve(W2 - om**2 * np.eye(W2.shape[0]) + 1j * om * basis.damping_matrix, phi)
        h_res = np.linalg.inv(K - om**2 * M + 1j * om * C)[1, 1]
        errors[fr] = abs(h_modal + h_res - h_full) / abs(h_full)
    assert max(errors.values()) < 0.05, errors
    assert errors[80.0] < 0.01, errors


def test_truncated_basis_has_no_rail_residual(piece):
    # ModalBasis.truncated cannot carry the damping block over exactly (it would need the
    # coupling of the dropped modes with the residual through C), so it drops it rather
    # than hand a coupled run an inconsistent oscillator
    _, basis = piece
    assert basis.rail_residual is not None
    assert basis.truncated(20.0).rail_residual is None
    k, m, c = basis.truncated(20.0).rail_residual_at(0, 0.0)
    assert not k.any() and not m.any() and not c.any()


@pytest.fixture(scope="module")
def piece_coupled(piece):
    """The piece with the 80 Hz residual and its node-pair blocks for points ≤ 4 m apart."""
    model, _ = piece
    bridge = load(models_dir() / "bridges" / "viaduct_22x25.toml")
    return model, basis_from_model(model, 30.0, bridge.modal.damping_ratio, rail_residual_shifts_Hz=[80.0],
                                   rail_residual_coupling_m=4.0)


def test_shared_residual_of_one_point_is_the_wheels_own(piece_coupled):
    _, basis = piece_coupled
    for line, x in POINTS:
        for shared, own in zip(basis.rail_residual_group([(line, x)]), basis.rail_residual_at(line, x), strict=True):
            np.testing.assert_allclose(shared, own, rtol=0, atol=1e-12 * np.abs(own).max())


# the two axles of a gondola bogie (wheelbase 1.83 m) on both rails, over the span
BOGIE = [(0, 12.8), (0, 14.63), (1, 12.8), (1, 14.63)]


def _bogie_loads(model, basis):
    E = np.stack([rail_load_vector(model, line, x, c) for line, x in BOGIE for c in (1, 2)], axis=1)
    phi = np.concatenate([basis.at(line, np.array([x]))[0][1:3] for line, x in BOGIE])  # (8, n_modes)
    return E, phi


def test_shared_residual_keeps_the_static_cross_flexibility(piece_coupled):
    """Between the four wheels of a bogie the shared residual's static flexibility is the
    truncated modes' one, eᵢᵀ (K⁻¹ − Φ Ω⁻² Φᵀ) eⱼ, cross terms included (per-wheel
    residuals have none: next axle 15 % of the point value laterally, 5 % vertically)."""
    model, basis = piece_coupled
    K, _, _ = basis.rail_residual_group(BOGIE)
    E, phi = _bogie_loads(model, basis)
    reference = E.T @ sla.splu(model.K.tocsc()).solve(E) - phi @ (phi.T / basis.omega[:, None] ** 2)
    n_r = K.shape[0] // len(BOGIE)
    disp = np.concatenate([[n_r * i, n_r * i + 1] for i in range(len(BOGIE))])
    np.testing.assert_allclose(np.linalg.inv(K)[np.ix_(disp, disp)], reference, rtol=0,
                               atol=1e-9 * np.abs(reference).max())
    assert abs(reference[0, 2]) > 0.1 * abs(reference[0, 0])  # lateral, next axle: a real coupling


def test_shared_residual_gives_the_vertical_cross_receptance_at_its_shift(piece_coupled):
    """At its 80 Hz shift the shared Ritz space holds the harmonic responses of all four
    loads, so modes plus shared residual give the finite-element vertical receptance
    between the axles (measured 0.2 %; 5.6 % at 20 Hz, 20 % at 50 Hz), where per-wheel
    residuals leave the cross term to the modes alone (99 % off at 80 Hz). Laterally it
    is weaker: 9 % at 80 Hz, 42–62 % at 20–50 Hz for the next axle."""
    model, basis = piece_coupled
    K, M, C = basis.rail_residual_group(BOGIE)
    E, phi = _bogie_loads(model, basis)
    n_r = K.shape[0] // len(BOGIE)
    disp = np.concatenate([[n_r * i, n_r * i + 1] for i in range(len(BOGIE))])
    om = 2 * np.pi * 80.0
    H_fe = E.T @ sla.spsolve((model.K - om**2 * model.M + 1j * om * model.C).tocsc(), E.astype(complex))
    W2 = np.diag(basis.omega**2)
    H_modes = phi @ np.linalg.solve(W2 - om**2 * np.eye(W2.shape[0]) + 1j * om * basis.damping_matrix, phi.T)
    H = H_modes + np.linalg.inv(K - om**2 * M + 1j * om * C)[np.ix_(disp, disp)]
    cross = abs(H[1, 3] - H_fe[1, 3]) / abs(H_fe[1, 3])  # vertical, wheel 0 -> next axle
    alone = abs(H_modes[1, 3] - H_fe[1, 3]) / abs(H_fe[1, 3])
    assert cross < 0.01
    assert alone > 0.5


def test_track_lateral_modes_are_those_moving_the_rails_not_the_deck(piece):
    """On the piece 27 of the 36 modes up to 30 Hz move the rails laterally with the deck
    axis less than 10 % as much (10.1–29 Hz). None of them bends the deck vertically
    (deck u_z ≥ 1 % of the largest), and every mode moving the deck laterally by 10 % of
    the most any mode does is left out of them (7.8, 10.9, 11.1 and 16.6 Hz; at 11.1 Hz
    the rails move 33 times as much as the deck, a track mode mixed with the deck's at
    10.9 Hz)."""
    _, basis = piece
    track = track_lateral_modes(basis.shape, basis.midspan)
    assert track.sum() == 27 and basis.n_modes == 36
    assert np.all(basis.frequencies_Hz[track] > 10.0)
    deck_z = np.abs(basis.midspan[:, 2, :]).max(axis=0)
    assert not np.any(track & (deck_z >= 0.01 * deck_z.max()))
    deck_y = np.abs(basis.midspan[:, 1, :]).max(axis=0)
    lateral_deck = deck_y >= 0.1 * deck_y.max()
    np.testing.assert_allclose(basis.frequencies_Hz[lateral_deck], [7.75, 10.92, 11.11, 16.61], atol=0.01)
    assert not np.any(track & lateral_deck)
