"""fowt-tune's OpenFAST model reader: its own copy of openfast-io's FAST_reader (no ROSCO
toolbox, bounded reads), leaving openfast-io whole for ROSCO's toolbox in the same process."""

from __future__ import annotations

import re
import shutil
import sys

import pytest

import openfast_io  # noqa: E402  (a test dependency: missing is a failure)

from fowt_tune.inputs.errors import InputError  # noqa: E402
from fowt_tune.readers import openfast_model  # noqa: E402
from fowt_tune.simulate.openfast_deck import rosco_example_model  # noqa: E402

ELASTODYN = "IEA-15-240-RWT-UMaineSemi_ElastoDyn.dat"


def test_model_reader_does_not_leave_a_rosco_less_openfast_io_behind(monkeypatch):
    """A regression of the full suite: after fowt-tune read a model (openfast-io's FAST_reader
    imported with ROSCO's toolbox blocked, for speed), ROSCO's toolbox in the same process
    (``turbine.load_from_fast`` -> ``read_DISCON_in``) failed with ``NameError: read_DISCON``.
    The reader keeps its ROSCO-less copy to itself: ``import openfast_io.FAST_reader`` is
    a whole module."""
    for name in ("openfast_io.FAST_reader", "rosco.toolbox.utilities"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.delattr(openfast_io, "FAST_reader", raising=False)
    monkeypatch.setattr(openfast_model, "_READER", None)
    model = openfast_model.read_model(rosco_example_model())
    assert model["ElastoDyn"]["TipRad"] > 0
    ours = openfast_model._fast_reader_module()
    assert ours.ROSCO is False and not hasattr(ours, "read_DISCON")
    assert "openfast_io.FAST_reader" not in sys.modules
    assert "FAST_reader" not in vars(openfast_io)
    assert "rosco.toolbox.utilities" not in sys.modules  # the block is lifted
    assert openfast_model._fast_reader_module() is ours  # imported once


@pytest.fixture(scope="module")
def model_copy(tmp_path_factory):
    """ROSCO 2.10's UMaineSemi OpenFAST model in a scratch folder (blades linked)."""
    fst = rosco_example_model()
    root = tmp_path_factory.mktemp("model")
    shutil.copytree(fst.parent, root / "semi", ignore=shutil.ignore_patterns("linearizations"))
    (root / "IEA-15-240-RWT").symlink_to(fst.parent.parent / "IEA-15-240-RWT")
    return root / "semi" / fst.name


@pytest.mark.parametrize("cut", ["END", "outlist"])
def test_a_file_cut_before_its_end_line_is_an_error_not_a_hang(model_copy, cut):
    """openfast-io reads an OutList until its END line, forever at the end of a file without
    one (hypothesis found it: an edited ElastoDyn file hung init). The reader names the file
    after at most EOF_READS reads past its end."""
    elastodyn = model_copy.parent / ELASTODYN
    text = elastodyn.read_text()
    try:
        if cut == "END":  # the channels kept, the END line and what follows gone
            broken = re.split(r"(?m)^END\b", text)[0]
        else:  # the file stops at the OutList header
            broken = text[:text.index("OutList")] + "OutList\n"
        elastodyn.write_text(broken)
        with pytest.raises(InputError, match="ends before the END line") as info:
            openfast_model.read_model(model_copy)
        assert info.value.path.name == ELASTODYN
    finally:
        elastodyn.write_text(text)
