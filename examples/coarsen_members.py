"""Copy an OpenFAST model with its HydroDyn members divided more coarsely (a declared model
change that makes a flight cheaper).

OpenFAST's input-output solve differences every HydroDyn Morison node: the IEA-22 semi's
members divided every 0.5 m (966 nodes) cost about 19 min of one core per 60 s flown. Where
the members carry only viscous drag (``PropPot`` True: added mass, wave excitation and
hydrostatics come from WAMIT), a coarser division changes only how finely that drag is
integrated; the campaigns check the change against the full model on one flight.

Usage::

    python examples/coarsen_members.py MODEL.fst --division 2.0 -o OUTDIR

copies the model's folder (and the sibling folders it names, as ``fowt-tune upgrade-model``
does) into OUTDIR and sets every member's ``MDivSize`` to at least ``--division`` metres,
listing the members changed.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def coarsen(fst, division: float, outdir) -> Path:
    """Write the copy; return its ``.fst``.

    Parameters
    ----------
    fst : str or Path
        An OpenFAST v5.0.0 model.
    division : float
        Smallest member division length. [m]
    outdir : str or Path

    Returns
    -------
    Path
    """
    from fowt_tune.inputs.openfast_upgrade import _file_value, _key_lines, upgrade_model
    from fowt_tune.outputs.files import write_outputs

    up = upgrade_model(fst)
    if up.changed:
        raise SystemExit(f"{fst}: not in the OpenFAST v5.0.0 format; run fowt-tune "
                         "upgrade-model first")
    main_text = (up.base / up.fst).read_text()
    hydro = Path(up.fst.parent / _file_value(main_text.splitlines(), "HydroFile"))
    lines = (up.base / hydro).read_text().split("\n")
    at = _key_lines(lines)["nmembers"]
    n = int(lines[at].split()[0])
    names = lines[at + 1].split()
    col = names.index("MDivSize")
    changed = []
    for i in range(at + 3, at + 3 + n):
        words = lines[i].split()
        if float(words[col]) < division:
            changed.append(f"member {words[0]}: MDivSize {words[col]} -> {division:g} m")
            words[col] = f"{division:g}"
            comment = lines[i].split("!", 1)[1] if "!" in lines[i] else ""
            lines[i] = "  ".join(words[:len(names)]) + (f"   !{comment}" if comment else "")
    files = {Path(outdir) / rel: content for rel, content in up.files.items()}
    files[Path(outdir) / hydro] = "\n".join(lines)
    write_outputs(files, force=True)
    for line in changed:
        print(f"{hydro}: {line}")
    return Path(outdir) / up.fst


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("fst", type=Path)
    parser.add_argument("--division", type=float, required=True, help="[m]")
    parser.add_argument("-o", "--outdir", type=Path, required=True)
    args = parser.parse_args(argv)
    print(f"wrote {coarsen(args.fst, args.division, args.outdir)}")


if __name__ == "__main__":
    main()
