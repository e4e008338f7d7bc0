"""The OpenFAST model reader leaves openfast-io whole for ROSCO's toolbox in the same process."""

from __future__ import annotations

import sys

import pytest

openfast_io = pytest.importorskip("openfast_io")

from fowt_tune.readers import openfast_model  # noqa: E402
from fowt_tune.simulate.openfast_deck import rosco_example_model  # noqa: E402


def test_model_reader_does_not_leave_a_rosco_less_openfast_io_behind(monkeypatch):
    """A regression of the full suite: after fowt-tune read a model (openfast-io's FAST_reader
    imported with ROSCO's toolbox blocked, for speed), ROSCO's toolbox in the same process
    (``turbine.load_from_fast`` -> ``read_DISCON_in``) failed with ``NameError: read_DISCON``.
    The reader keeps its ROSCO-less copy to itself: the next ``import openfast_io.FAST_reader``
    is a new, whole module."""
    for name in ("openfast_io.FAST_reader", "rosco.toolbox.utilities"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.delattr(openfast_io, "FAST_reader", raising=False)
    monkeypatch.setattr(openfast_model, "_READER_WITHOUT_ROSCO", None)
    fst = rosco_example_model()
    model = openfast_model.read_model(fst)
    assert model["ElastoDyn"]["TipRad"] > 0
    ours = openfast_model._fast_reader_module()
    assert ours.ROSCO is False and not hasattr(ours, "read_DISCON")
    assert "openfast_io.FAST_reader" not in sys.modules
    assert "FAST_reader" not in vars(openfast_io)
    assert "rosco.toolbox.utilities" not in sys.modules  # the block is lifted
    assert openfast_model._fast_reader_module() is ours  # imported once
