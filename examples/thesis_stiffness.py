"""The thesis's Figures 3 and 4 through the FMU: the open-loop tip position of
the flexible beam against the rigid link under the same 0.1 N.m step torque,
for the thesis beam (EI = 14.7917 N.m2, Fig. 3) and a stiff one (EI = 100,
Fig. 4), over the thesis run (two periods of the first flexible mode of the
thesis beam, every 3 ms). As the stiffness grows, the tip follows the rigid
link ever more closely.

Writes <out>/stiffness.csv, <out>/figure3.png and <out>/figure4.png.
Usage: python examples/thesis_stiffness.py [path/to/FlexibleBeam.fmu] [out_dir]
"""

import pathlib
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu

from thesis_figures import tip_against_rigid_link, write_csv

# The thesis's assumed shapes (FlexibleBeam's basis item 1; its default is
# the free system's modes).
CLAMPED_FREE = 1

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUTPUTS = ["tip_position", "rigid_tip_position", "tip_deflection"]
FIGURES = ((3, 14.7917, "Response of a flexible beam"), (4, 100.0, "Response of a beam with high stiffness"))


def main():
    fmu = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "fmu" / "FlexibleBeam.fmu"
    out = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else ROOT / "target" / "thesis"
    out.mkdir(parents=True, exist_ok=True)
    exp = read_model_description(str(fmu)).defaultExperiment
    stop, step = float(exp.stopTime), float(exp.stepSize)

    runs = {ei: simulate_fmu(str(fmu), stop_time=stop, output_interval=step, output=OUTPUTS,
                             start_values={"tau_in": 0.1, "EI": ei, "basis": CLAMPED_FREE})
            for _, ei, _ in FIGURES}
    t = runs[FIGURES[0][1]]["time"]
    # Columns figure3_... (EI = 14.7917) and figure4_... (EI = 100).
    csv = out / "stiffness.csv"
    write_csv(csv, t, {f"figure{number}": runs[ei] for number, ei, _ in FIGURES}, OUTPUTS)
    for number, ei, title in FIGURES:
        r = runs[ei]
        png = out / f"figure{number}.png"
        tip_against_rigid_link(png, t, r, f"{title} (thesis Fig. {number}): EI = {ei:g} N.m2, 0.1 N.m step, open loop")
        lag = np.max(np.abs(r["tip_position"] - r["rigid_tip_position"]))
        print(f"EI = {ei:>8g}: largest |tip - rigid link| {lag:.5f} m of {r['rigid_tip_position'][-1]:.5f} m")
        print(f"wrote {png}")
    print(f"wrote {csv}")


if __name__ == "__main__":
    main()
