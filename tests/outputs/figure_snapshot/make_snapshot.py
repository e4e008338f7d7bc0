"""Redraw the figure snapshots of tests/outputs/test_figures.py (run on purpose, never by a test).

``python tests/outputs/figure_snapshot/make_snapshot.py`` draws the five figures from the
frozen folder beside this script (``iea15_quickstart``: schedule.csv and DISCON.IN as the
quick start wrote them) and the example case's plant, and writes them here. Run it in the
commit that changes what a figure draws, and look at the images before committing them.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
sys.path.insert(0, str(ROOT))


def main() -> None:
    from fowt_tune.inputs.case import load_case
    from fowt_tune.outputs import figure_data, plots
    from fowt_tune.readers.discon import read_discon

    frozen = HERE / "iea15_quickstart"
    data = figure_data.figure_data(figure_data.read_schedule_csv(frozen / "schedule.csv"),
                                   read_discon(frozen / "DISCON.IN"),
                                   load_case(ROOT / "examples" / "iea15_volturnus" / "case.yaml"))
    for path in plots.write_plots(data, HERE, force=True):
        print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
