"""Time-domain simulation of the reduced-order FOWT with ROSCO's compiled controller in the loop.

- :mod:`.model` — the nonlinear quasi-steady 2-DOF model (equations and validity).
- :mod:`.environment` — wind and wave inputs (constant, steps, files, Kaimal, JONSWAP; WAMIT
  excitation from :mod:`fowt_tune.readers.wamit`).
- :mod:`.run` — the time loop, run in a child process together with ROSCO.
- :mod:`.stats` — statistics, rainflow DEL and bilinear S-N damage.
- :mod:`.openfast_deck` — the OpenFAST engine's input deck: run folders (the model read by
  :mod:`fowt_tune.readers.openfast_model`, written with openfast-io), initial states.
- :mod:`.openfast` — the OpenFAST engine's run: OpenFAST (and TurbSim) run, outputs read and
  checked.
- :mod:`.turbsim` — TurbSim inputs (IEC Kaimal) and running TurbSim.
- :mod:`.openfast_runs` — several OpenFAST flights side by side, and sweeps, on
  :func:`fowt_tune.parallel.map_tasks`.
"""
