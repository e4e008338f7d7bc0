"""Assemble the NREL 5 MW on the OC3-Hywind spar as an OpenFAST v5.0.0 model.

The turbine (blades, airfoils, AeroDyn, ElastoDyn drivetrain and nacelle, ServoDyn with
ROSCO, InflowWind) is ROSCO 2.10.6's ``Examples/Test_Cases/NREL-5MW`` model as the ``rosco``
wheel installs it (OpenFAST v5 format, read and written with openfast-io). The OC3-Hywind
parts come from FAST v8's certification test 24 (``source/``, see NOTICE.md): the platform
mass and inertia, tower base and DOFs of its ElastoDyn file, its tower file, the HydroDyn
potential-flow model (WAMIT ``HydroData/spar.*``), additional stiffness/damping, Morison
members and wave settings, and the MoorDyn lines (rewritten in the MoorDyn v2 layout that
openfast-io writes). The AeroDyn tower table is the OC3 tower (6.5 m at 10 m to 3.87 m at
87.6 m, Cd 1, as in test 24's AeroDyn file).

Usage::

    python examples/nrel5mw_oc3spar/build_model.py [-o examples/nrel5mw_oc3spar/model]

writes ``<out>/NREL5MW_OC3Spar/NREL5MW_OC3Spar.fst`` and its files (the output folder is
replaced). The model's DISCON.IN is ROSCO's NREL-5MW example file; fly your own with
``fowt-tune simulate --engine openfast --model <out>/NREL5MW_OC3Spar/NREL5MW_OC3Spar.fst``.
"""

from __future__ import annotations

import argparse
import copy
import math
import shutil
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "source"
NAME = "NREL5MW_OC3Spar"
ELASTODYN = "NRELOffshrBsline5MW_OC3Hywind_ElastoDyn.dat"
TOWER = "NRELOffshrBsline5MW_OC3Hywind_ElastoDyn_Tower.dat"
HYDRODYN = "NRELOffshrBsline5MW_OC3Hywind_HydroDyn.dat"
MOORDYN = "NRELOffshrBsline5MW_OC3Hywind_MoorDyn.dat"
#: OC3 tower in AeroDyn: elevation [m], diameter [m] (test 24's AeroDyn15 file), Cd 1.
TOWER_AERO = ((10.0, 6.5), (17.76, 6.24), (25.52, 5.97), (33.28, 5.71), (41.04, 5.45),
              (48.8, 5.18), (56.56, 4.92), (64.32, 4.66), (72.08, 4.4), (79.84, 4.13),
              (87.6, 3.87))


def rosco_nrel5mw() -> Path:
    """ROSCO 2.10.6's NREL-5MW example model folder (the ``rosco`` wheel's)."""
    import importlib.metadata

    dist = importlib.metadata.distribution("rosco")
    path = Path(dist.locate_file("Examples/Test_Cases/NREL-5MW/NREL-5MW.fst"))
    if not path.is_file():
        raise SystemExit(f"ROSCO's NREL-5MW example not found at {path} (pip install rosco)")
    return path


def _words(path):
    return [line.split() for line in path.read_text().splitlines()]


def value(path, key):
    """The first word of the line whose parameter name is ``key`` (FAST input format)."""
    from fowt_tune.inputs.openfast_upgrade import line_key

    for line in path.read_text().splitlines():
        if (line_key(line) or "").lower() == key.lower():
            return line.split()[0].strip('"')
    raise KeyError(f"{key} not in {path}")


def number(path, key) -> float:
    return float(value(path, key))


def flag(path, key) -> bool:
    return value(path, key).lower() in ("true", "t")


def table(path, count_key, skip=2):
    """The rows under the line of ``count_key`` (after ``skip`` header lines)."""
    rows = _words(path)
    from fowt_tune.inputs.openfast_upgrade import line_key

    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        if (line_key(line) or "").lower() == count_key.lower():
            n = int(float(line.split()[0]))
            return rows[i + 1 + skip:i + 1 + skip + n]
    raise KeyError(f"{count_key} not in {path}")


def matrix(path, key):
    """The 6x6 matrix whose first row carries ``key`` (HydroDyn AddCLin, AddBLin, ...)."""
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        words = line.split()
        if len(words) > 6 and words[6] == key:
            return np.array([[float(w) for w in lines[i + k].split()[:6]] for k in range(6)])
    raise KeyError(f"{key} not in {path}")


def read_turbine(fst: Path) -> dict:
    import openfast_io.FAST_reader as reader_module

    reader = reader_module.InputReader_OpenFAST()
    reader.FAST_InputFile = fst.name
    reader.FAST_directory = str(fst.parent)
    saved, reader_module.ROSCO = reader_module.ROSCO, False
    try:
        reader.execute()
    finally:
        reader_module.ROSCO = saved
    return reader.fst_vt


def set_platform(vt):
    """ElastoDyn: OC3 platform DOFs, mass, inertia, tower base and tower file."""
    ed, src = vt["ElastoDyn"], SOURCE / ELASTODYN
    for key in ("PtfmSgDOF", "PtfmSwDOF", "PtfmHvDOF", "PtfmRDOF", "PtfmPDOF", "PtfmYDOF"):
        ed[key] = flag(src, key)
    for key in ("TowerHt", "TowerBsHt", "PtfmCMxt", "PtfmCMyt", "PtfmCMzt", "PtfmRefzt",
                "PtfmMass", "PtfmRIner", "PtfmPIner", "PtfmYIner"):
        ed[key] = number(src, key)
    ed["TwrFile"] = f"{NAME}_ElastoDyn_tower.dat"
    vt["ElastoDynTower"] = read_tower(SOURCE / TOWER)
    outs = vt["outlist"]["ElastoDyn"]
    for name in ("PtfmSurge", "PtfmHeave", "PtfmPitch", "PtfmRoll", "PtfmYaw", "TwrBsMyt",
                 "RotThrust", "NcIMURAys"):
        if name in outs:
            outs[name] = True


def read_tower(path: Path) -> dict:
    """An ElastoDyn tower file (the layout is unchanged since FAST v8) as openfast-io reads it."""
    import openfast_io.FAST_reader as reader_module

    reader = reader_module.InputReader_OpenFAST()
    reader.read_ElastoDynTower(str(path))
    return reader.fst_vt["ElastoDynTower"]


def set_tower_aero(vt):
    ad = vt["AeroDyn"]
    ad["NumTwrNds"] = len(TOWER_AERO)
    ad["TwrElev"] = [z for z, _ in TOWER_AERO]
    ad["TwrDiam"] = [d for _, d in TOWER_AERO]
    n = len(TOWER_AERO)
    ad["TwrCd"], ad["TwrTI"] = [1.0] * n, [0.1] * n
    ad["TwrCb"], ad["TwrCp"], ad["TwrCa"] = [0.0] * n, [0.0] * n, [0.0] * n


def hydrodyn(template: dict) -> dict:
    """OC3 HydroDyn from test 24's file, in the openfast-io v5 dictionary layout."""
    src = SOURCE / HYDRODYN
    hd = copy.deepcopy(template)
    # RdtnDT DEFAULT: the glue code's DT (test 24's 0.0125 s), so that a flight flown at
    # another step keeps the radiation kernel's step consistent with it
    hd.update(PotMod=int(number(src, "PotMod")), ExctnMod=1, ExctnDisp=0, ExctnCutOff=10.0,
              PtfmYMod=0, PtfmRefY=0.0, PtfmYCutOff=0.01, NExctnHdg=36,
              RdtnMod=int(number(src, "RdtnMod")), RdtnTMax=number(src, "RdtnTMax"),
              RdtnDT="DEFAULT", NBody=1, NBodyMod=1, PotFile=["HydroData/spar"],
              WAMITULEN=[number(src, "WAMITULEN")], PtfmRefxt=[0.0], PtfmRefyt=[0.0],
              PtfmRefzt=[0.0], PtfmRefztRot=[0.0], PtfmVol0=[number(src, "PtfmVol0")],
              PtfmCOBxt=[number(src, "PtfmCOBxt")], PtfmCOByt=[number(src, "PtfmCOByt")],
              NAddDOF=[0], MnDrift=0, NewmanApp=0, DiffQTF=0, SumQTF=0,
              AddF0=[0.0] * 6, AddCLin=matrix(src, "AddCLin"), AddBLin=matrix(src, "AddBLin"),
              AddBQuad=matrix(src, "AddBQuad"), WaveDisp=0, AMMod=0, HstMod=0)
    ax = table(src, "NAxCoef")
    hd.update(NAxCoef=len(ax), AxCoefID=[int(r[0]) for r in ax],
              AxCd=[float(r[1]) for r in ax], AxCa=[float(r[2]) for r in ax],
              AxCp=[float(r[3]) for r in ax], AxFDMod=[0] * len(ax),
              AxVnCOff=[0.0] * len(ax), AxFDLoFSc=[1.0] * len(ax))
    joints = table(src, "NJoints")
    hd.update(NJoints=len(joints), JointID=[int(r[0]) for r in joints],
              Jointxi=[float(r[1]) for r in joints], Jointyi=[float(r[2]) for r in joints],
              Jointzi=[float(r[3]) for r in joints], JointAxID=[int(r[4]) for r in joints],
              JointOvrlp=[int(r[5]) for r in joints])
    props = table(src, "NPropSets")
    hd.update(NPropSetsCyl=len(props), CylPropSetID=[int(r[0]) for r in props],
              CylPropD=[float(r[1]) for r in props], CylPropThck=[float(r[2]) for r in props],
              NPropSetsRec=0, RecPropSetID=[], RecPropA=[], RecPropB=[], RecPropThck=[])
    lines = src.read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if "SIMPLE HYDRODYNAMIC COEFFICIENTS" in line)
    names, values = lines[at + 1].split(), [float(w) for w in lines[at + 3].split()]
    simple = dict(zip(names, values))
    for ours in ("Cd", "CdMG", "Ca", "CaMG", "Cp", "CpMG", "AxCd", "AxCdMG", "AxCa",
                 "AxCaMG", "AxCp", "AxCpMG"):
        hd[f"CylSimpl{ours}"] = simple.get(f"Simpl{ours}", 0.0)
    hd["CylSimplCb"], hd["CylSimplCbMG"] = 1.0, 1.0
    hd.update(NCoefDpthCyl=0, NCoefDpthRec=0, NCoefMembersCyl=0, NCoefMembersRec=0)
    for key in [k for k in hd if k.startswith(("CylDpth", "RecDpth", "CylMember",
                                                "RecMember"))]:
        hd[key] = []
    hd["MemberID_HydCCyl"], hd["MemberID_HydCRec"] = [], []
    members = table(src, "NMembers")
    n = len(members)
    hd.update(NMembers=n, MemberID=[int(r[0]) for r in members],
              MJointID1=[int(r[1]) for r in members], MJointID2=[int(r[2]) for r in members],
              MPropSetID1=[int(r[3]) for r in members],
              MPropSetID2=[int(r[4]) for r in members], MSecGeom=[1] * n,
              MSpinOrient=[0.0] * n, MDivSize=[float(r[5]) for r in members],
              MCoefMod=[int(r[6]) for r in members], MHstLMod=[1] * n,
              PropPot=[r[7].lower() in ("true", "t") for r in members])
    hd.update(NFillGroups=0, FillNumM=[], FillMList=[], FillFSLoc=[], FillDens=[],
              NMGDepths=0, MGDpth=[], MGThck=[], MGDens=[], NMOutputs=0, MemberID_out=[],
              NOutLoc=[], NodeLocs=[], NJOutputs=0, JOutLst=[0], HDSum=False, OutAll=False,
              OutSwtch=2)
    return hd


def seastate(template: dict) -> dict:
    """Still-water defaults of the run (fowt-tune sets the sea per flight); OC3 depth."""
    src = SOURCE / HYDRODYN
    ss = copy.deepcopy(template)
    ss.update(WtrDens='"default"', WtrDpth='"default"', MSL2SWL='"default"',
              Z_Depth='"default"', NZ=15, WaveMod=int(number(src, "WaveMod")),
              WaveTMax=number(src, "WaveTMax"), WaveDT=number(src, "WaveDT"),
              WaveHs=number(src, "WaveHs"), WaveTp=number(src, "WaveTp"),
              WvLowCOff=0.111527, WvHiCOff=3.2, WaveSeed1=int(number(src, "WaveSeed(1)")),
              WvDiffQTF=False, WvSumQTF=False, NWaveKin=0, WaveKinxi=[], WaveKinyi=[],
              WaveKinzi=[])
    return ss


def moordyn(template: dict) -> dict:
    """The three OC3 lines (MoorDyn v1 file of test 24) in openfast-io's MoorDyn layout."""
    src = SOURCE / MOORDYN
    md = copy.deepcopy(template)
    types = table(src, "NTypes")
    md.update(Name=[r[0] for r in types], Diam=[float(r[1]) for r in types],
              MassDen=[float(r[2]) for r in types], EA=[[float(r[3])] for r in types],
              BA_zeta=[[float(r[4])] for r in types], EI=[0.0] * len(types),
              Cd=[float(r[7]) for r in types], Ca=[float(r[5]) for r in types],
              CdAx=[float(r[8]) for r in types], CaAx=[float(r[6]) for r in types],
              NonLinearEA=[None] * len(types), Cl=[None] * len(types),
              dF=[None] * len(types), cF=[None] * len(types))
    points = table(src, "NConnects")
    kind = {"fixed": "Fixed", "vessel": "Vessel", "connect": "Free"}
    md.update(Point_ID=[int(r[0]) for r in points],
              Attachment=[kind[r[1].lower()] for r in points],
              X=[float(r[2]) for r in points], Y=[float(r[3]) for r in points],
              Z=[float(r[4]) for r in points], M=[float(r[5]) for r in points],
              V=[float(r[6]) for r in points], CdA=[float(r[10]) for r in points],
              CA=[float(r[11]) for r in points])
    lines = table(src, "NLines")
    md.update(Line_ID=[int(r[0]) for r in lines], LineType=[r[1] for r in lines],
              UnstrLen=[float(r[2]) for r in lines], NumSegs=[int(r[3]) for r in lines],
              AttachA=[r[4] for r in lines], AttachB=[r[5] for r in lines],
              Outputs=[r[6] for r in lines])
    names = ["DTM", "KBOT", "CBOT", "DTIC", "TMAXIC", "CDSCALEIC", "THRESHIC"]
    keys = ["dtM", "kbot", "cbot", "dtIC", "TmaxIC", "CdScaleIC", "threshIC"]
    md["option_names"] = names
    md["option_values"] = [number(src, k) for k in keys]
    md["Outputs"] = ["-"] * len(lines)
    return md


def build(out: Path) -> Path:
    """Write the model into ``out/NREL5MW_OC3Spar`` and return its ``.fst``."""
    from openfast_io.FAST_writer import InputWriter_OpenFAST

    turbine_fst = rosco_nrel5mw()
    vt = read_turbine(turbine_fst)
    semi = Path(turbine_fst).parents[1] / "IEA-15-240-RWT" / "IEA-15-240-RWT-UMaineSemi"
    template = read_turbine(semi / "IEA-15-240-RWT-UMaineSemi.fst")
    main, src = vt["Fst"], SOURCE / HYDRODYN
    # time step and Jacobian interval of OpenFAST's own OC3-Hywind regression test (r-test
    # 5MW_OC3Spar_DLL_WTurb_WavesIrr: DT 0.0125 s, input-output Jacobian every 1.5 s: with
    # it never updated the solve fails to converge once the platform has pitched a few
    # degrees); quadratic interpolation as ROSCO's NREL-5MW model (with r-test's linear one
    # the rotor diverges after 15 s with ROSCO in the loop)
    main.update(CompSeaSt=1, CompHydro=1, CompMooring=3, WtrDpth=number(src, "WtrDpth"),
                WtrDens=number(src, "WtrDens"), MSL2SWL=0.0, DT=0.0125, DT_UJac=1.5,
                InterpOrder=2, NumCrctn=0, ModCoupling=1, TMax=60.0, OutFileFmt=2,
                DT_Out=0.05)
    set_platform(vt)
    set_tower_aero(vt)
    vt["HydroDyn"] = hydrodyn(template["HydroDyn"])
    vt["SeaState"] = seastate(template["SeaState"])
    vt["MoorDyn"] = moordyn(template["MoorDyn"])
    vt["WaterKin"] = {}
    vt.pop("DISCON_in", None)  # the model keeps ROSCO's file as it is
    for module in ("HydroDyn", "SeaState", "MoorDyn"):
        vt["outlist"][module] = copy.deepcopy(template["outlist"].get(module, {}))
    dest = out / NAME
    if dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    shutil.copytree(SOURCE / "HydroData", dest / "HydroData")
    shutil.copy2(turbine_fst.parent / "Cp_Ct_Cq.NREL5MW.txt", dest / "Cp_Ct_Cq.NREL5MW.txt")
    discon = (turbine_fst.parent / "DISCON.IN").read_text()
    (dest / "DISCON.IN").write_text(discon)
    vt["ServoDyn"]["DLL_InFile"] = "DISCON.IN"
    writer = InputWriter_OpenFAST()
    writer.fst_vt = vt
    writer.FAST_runDirectory = str(dest)
    writer.FAST_namingOut = NAME
    writer.execute()
    return dest / f"{NAME}.fst"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-o", "--outdir", type=Path, default=HERE / "model",
                        help="folder to write the model into (default: %(default)s)")
    args = parser.parse_args(argv)
    fst = build(args.outdir)
    print(f"wrote {fst}")


if __name__ == "__main__":
    main()
