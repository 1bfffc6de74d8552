"""What the coupled model's modal basis is made of, at the rails: the modes per frequency
band, whether each moves the rails mostly laterally or vertically, and how localised it
is (the largest share of its rail amplitude² inside any stretch of track as long as the
train). The modes' number sets the size of the dense block that the wheels make in the
Newton matrix, so this says what the sparse LU of ``benchmarks/crossing.py`` pays for.

    python benchmarks/modal_content.py            # the reference crossing's basis (cached)

Prints figures; asserts nothing.
"""

from __future__ import annotations

import argparse

import numpy as np

from railbridge.config import from_mapping
from railbridge.scenario import STUDY_TRAIN, Scenario
from railbridge.simulate import build
from railbridge.structure.reduction import TRACK_LATERAL_DECK_SHARE, track_lateral_modes


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bands", type=float, nargs="*", default=[0, 5, 10, 15, 20, 25, 30.001],
                   help="band edges [Hz]")
    args = p.parse_args()
    sc, _ = from_mapping(Scenario, {"name": "modal-content", "train": list(STUDY_TRAIN), "speed_kmh": 80,
                                    "irregularity": {"spectrum": "smooth"}})
    model = build(sc)
    b = model.basis
    x = b.x[0]
    lat = np.abs(b.shape[:, :, 1, :]).max(axis=(0, 1))  # rail u_y per unit modal coordinate, both rails
    vert = np.abs(b.shape[:, :, 2, :]).max(axis=(0, 1))
    amp2 = (b.shape[:, :, 1, :] ** 2 + b.shape[:, :, 2, :] ** 2).sum(axis=0)
    cum = np.concatenate([np.zeros((1, b.n_modes)), np.cumsum(0.5 * (amp2[1:] + amp2[:-1]) * np.diff(x)[:, None],
                                                              axis=0)])
    s_axles = [w.s_from_front for w in model.train.layout.wheelsets]
    length = max(s_axles) - min(s_axles)  # first to last axle
    ends = np.searchsorted(x, x + length).clip(max=x.size - 1)
    share = np.max((cum[ends] - cum) / cum[-1], axis=0)
    f = b.frequencies_Hz
    top = max(lat.max(), vert.max())
    track = track_lateral_modes(b.shape, b.midspan)
    z = b.damping_ratio
    moves = np.maximum(lat, vert) >= 0.01 * top
    print(f"modal basis: {b.n_modes} modes <= {f.max():.1f} Hz; rails tabulated over x = {x[0]:.0f} … {x[-1]:.0f} m; "
          f"window {length:.0f} m (first to last axle) = {length / (x[-1] - x[0]):.2f} of the tabulated track")
    for lo, hi in zip(args.bands[:-1], args.bands[1:], strict=True):
        k = (f >= lo) & (f < hi)
        if not k.any():
            continue
        lateral = int(np.sum(k & moves & (lat > vert)))
        vertical = int(np.sum(k & moves & (lat <= vert)))
        print(f"{lo:5.1f}–{hi:5.1f} Hz: {k.sum():4d} modes: {lateral:4d} lateral, {vertical:4d} vertical at the rails, "
              f"{k.sum() - lateral - vertical:3d} hardly moving them (< 1 %); share of rail amplitude² in the best "
              f"train-long window: median {np.median(share[k]):.2f}, largest {share[k].max():.2f}; "
              f"track lateral modes (deck ≤ {TRACK_LATERAL_DECK_SHARE:g} of the rails) {int(np.sum(k & track)):4d}"
              + (f", their median ζ {np.median(z[k & track]):.2f}" if (k & track).any() else ""))


if __name__ == "__main__":
    main()
