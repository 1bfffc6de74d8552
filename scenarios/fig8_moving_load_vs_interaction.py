"""The study's Fig. 8 comparison: bridge midspan displacement and acceleration of the
moving-load model against the vehicle–structure interaction model, loaded train at
120 km/h on smooth track (same modal basis for both).

    python scenarios/fig8_moving_load_vs_interaction.py [--spans N] [--out DIR]
"""

import argparse
from pathlib import Path

import numpy as np

from railbridge.config import from_mapping
from railbridge.scenario import STUDY_TRAIN, Scenario
from railbridge.simulate import simulate
from railbridge.structure.moving_load import moving_load_response
from railbridge.vehicles import axle_loads

p = argparse.ArgumentParser()
p.add_argument("--spans", type=int, default=None)
p.add_argument("--out", type=Path, default=Path("out/fig8"))
args = p.parse_args()
table = {"name": "fig8", "train": list(STUDY_TRAIN), "speed_kmh": 120, "irregularity": {"spectrum": "smooth"}}
if args.spans:
    table["structure"] = {"spans": args.spans}
scenario, _ = from_mapping(Scenario, table)
models = []
vsi = simulate(scenario, progress=None, on_model=models.append)
positions, loads = axle_loads(list(STUDY_TRAIN))
x_front0 = float(vsi.channels["train_position"][0] + positions[0])
ml = moving_load_response(models[0].basis, positions, loads, scenario.speed, x_front0=x_front0,
                          x_end=models[0].bridge_length + scenario.structure.margin_after_bridge,
                          full_damping=scenario.structure.full_modal_damping)
uz_vsi = np.max(np.abs(vsi.channels["midspan_disp"][:, :, 0]), axis=0)
uz_ml = np.max(np.abs(ml.uz), axis=0)
diff = uz_vsi / uz_ml - 1
print("span | max |w| interaction [mm] | moving load [mm] | difference")
for i, (a, b, d) in enumerate(zip(uz_vsi, uz_ml, diff, strict=True)):
    print(f"{i + 1:4d} | {1e3 * a:8.3f} | {1e3 * b:8.3f} | {100 * d:+6.2f} %")
print(f"largest difference {100 * np.max(np.abs(diff)):.2f} %")

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

span = int(np.argmax(uz_ml))
fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, layout="constrained")
a1.plot(vsi.time, vsi.channels["midspan_acc"][:, span, 0], lw=0.8, label="interaction")
a1.plot(ml.time, ml.az[:, span], lw=0.8, label="moving load")
a2.plot(vsi.time, 1e3 * vsi.channels["midspan_disp"][:, span, 0], lw=0.9, label="interaction")
a2.plot(ml.time, 1e3 * ml.uz[:, span], lw=0.9, ls="--", label="moving load")
a1.set_ylabel("acceleration [m/s²]")
a2.set_ylabel("displacement [mm]")
a2.set_xlabel("time [s]")
a1.set_title(f"midspan of span {span + 1}, loaded train, 120 km/h, smooth track")
a1.legend()
a2.legend()
args.out.mkdir(parents=True, exist_ok=True)
fig.savefig(args.out / "fig8_moving_load_vs_interaction.png", dpi=150)
print(f"wrote {args.out / 'fig8_moving_load_vs_interaction.png'}")
