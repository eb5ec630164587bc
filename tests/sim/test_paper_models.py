"""`efish paper --study models`: the paper's open-loop runs on the 2-D and the 3-D model side by
side (ctest `paper_models`, label validation; run by `ctest --preset validation` or
scripts/report.sh). The plumbing and the refusals are tested in the default suite
(Cli.ModelsStudyPutsBothElectricModelsSideBySide).
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

from test_paper_report import COARSE_3D, EFISH, SRC


class ModelsSideBySide(unittest.TestCase):
    """`efish paper --study models` at the coarse 3-D mesh, 6 s a run (the nose passes A at
    about 5.4 s; about 8 min on two cores): both models see object A with their side and front
    electrodes, and the 3-D drops are smaller than the 2-D ones (docs/eta.md: the 2-D model
    overestimates every sensed change 1.5-5.5x at the scenes it compared)."""

    def test_the_3d_model_sees_a_with_smaller_drops_than_2d(self):
        with tempfile.TemporaryDirectory(prefix="efish_models_") as out:
            sets = [a for kv in COARSE_3D[1:-1] for a in ("--set-3d", kv)]
            subprocess.run([EFISH, "paper", "--study", "models", "--out", out,
                            "--set", "simulation.duration_s=6", "--scenarios",
                            os.path.join(SRC, "paper")] + sets, check=True)
            with open(os.path.join(out, "models.json")) as fh:
                rows = {r["quantity"]: r for r in json.load(fh)["rows"]}
            for quantity in ("I3 drop near A (right)", "I2 drop near A"):
                r = rows[quantity]
                print(f"  {quantity}: 2-D {r['2d']}, 3-D {r['3d']}, ratio {r['ratio_3d_2d']}",
                      file=sys.stderr)
                self.assertGreater(r["2d"], 0.0, quantity)
                self.assertGreater(r["3d"], 0.0, quantity)
                self.assertLess(r["ratio_3d_2d"], 1.0, quantity)
            for fig in ("models_fig09.png", "models_fig11.png", "models_fig13.png"):
                self.assertGreater(os.path.getsize(os.path.join(out, fig)), 1000, fig)


if __name__ == "__main__":
    unittest.main()
