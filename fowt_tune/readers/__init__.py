"""File readers, one module per format: DISCON.IN (:mod:`.discon`), ROSCO's Cp/Ct/Cq surface
(:mod:`.cp_surface`), OpenFAST linearizations (:mod:`.openfast_lin`), OpenFAST models
(:mod:`.openfast_model`, the one openfast-io model wrapper), WAMIT ``.1``/``.3``/``.hst``
(:mod:`.wamit`) and OpenFAST outputs (:mod:`.openfast_output`). They return the file's
content in SI with the source named in every error; what fowt-tune derives from it lives in
the layers above."""
